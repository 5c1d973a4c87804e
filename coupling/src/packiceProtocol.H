/*---------------------------------------------------------------------------*\
    packice coupling, OpenFOAM side: the protocol codec and transport.

    PROTOCOL.md, version 3: every message is multipart, frame 0 a UTF-8 JSON
    header, frames 1..k little-endian binary64 arrays, one per entry of the
    header's "arrays" list. This file knows nothing of OpenFOAM: plain C++11,
    so that the JSON library and the OpenFOAM headers never meet.

    Errors are thrown as packice::ProtocolError (a malformed or unexpected
    message) or packice::TimeoutError (no reply within the timeout).
\*---------------------------------------------------------------------------*/

#ifndef packiceProtocol_H
#define packiceProtocol_H

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace packice
{

static const int protocolVersion = 3;
extern const char* const frameConvention;   // compared verbatim in the hello
extern const char* const unitsConvention;   // "SI"

typedef std::array<double, 3> Vec3;

struct ProtocolError : std::runtime_error
{
    explicit ProtocolError(const std::string& what) : std::runtime_error(what) {}
};

struct TimeoutError : std::runtime_error
{
    explicit TimeoutError(const std::string& what) : std::runtime_error(what) {}
};

//- The motion object of PROTOCOL.md
struct Motion
{
    double timeRef = 0;
    Vec3 centre0{{0, 0, 0}};
    Vec3 centre{{0, 0, 0}};
    Vec3 angles{{0, 0, 0}};        // roll, pitch, yaw
    Vec3 velocity{{0, 0, 0}};
    Vec3 angularRates{{0, 0, 0}};  // p, q, r
};

//- One multipart message: frame 0 the header text, then the raw arrays
typedef std::vector<std::string> Frames;

struct Hello
{
    std::string solver;
    std::string openfoam;
    int ranks = 1;
    std::vector<std::string> patches;
    std::string symmetry;          // "none" | "y0"
    double time = 0;
    long index = 0;                // time index: 0 fresh, K on a restart from step K
    Vec3 domainMin{{0, 0, 0}}, domainMax{{0, 0, 0}};
    Vec3 zoneMin{{0, 0, 0}}, zoneMax{{0, 0, 0}};
};

struct Step
{
    long index = 0;
    double time = 0;
    double dt = 0;
    bool written = false;          // the fields at `time` were written before this step
    Vec3 forcePressure{{0, 0, 0}}, forceViscous{{0, 0, 0}};
    Vec3 momentPressure{{0, 0, 0}}, momentViscous{{0, 0, 0}};
    bool hasHullCentroid = false;  // optional entry "hull_centroid"
    Vec3 hullCentroid{{0, 0, 0}};
    std::vector<double> velocity;  // n*3, row-major
    std::vector<double> surfaceZ;  // n
    std::vector<double> alpha;     // n: alpha.water at the point (NaN: no alpha field)
};

struct Goodbye
{
    double time = 0;
    std::string reason;
};

//- Any reply of packice, decoded and checked
struct Reply
{
    std::string type;              // welcome | refuse | motion | stop | goodbye
    std::string reason;            // refuse, stop
    bool ok = false;               // stop
    long index = -1;               // motion
    std::string scene;             // welcome
    bool hasSurface = false;       // welcome
    double surfaceZMin = 0, surfaceZMax = 0;
    int surfaceN = 0;
    bool hasMotion = false;        // welcome, motion
    Motion motion;
    bool hasPoints = false;
    std::vector<double> points;    // m*3, row-major
    std::string header;            // the header text as received
};

// Encoders
Frames encode(const Hello& m);
Frames encode(const Step& m);
Frames encode(const Goodbye& m);

//- Decode a reply; `expected` lists the types that are acceptable here
Reply decode(const Frames& frames, const std::vector<std::string>& expected);


//- ZeroMQ REQ socket with send/receive timeouts and linger 0
class Channel
{
    void* context_;
    void* socket_;
    std::string endpoint_;
    double timeout_;

public:
    Channel(const std::string& endpoint, double timeoutSeconds);
    ~Channel();
    Channel(const Channel&) = delete;
    Channel& operator=(const Channel&) = delete;

    //- Send a request and wait for the reply (TimeoutError after timeout)
    Frames request(const Frames& frames);

    const std::string& endpoint() const { return endpoint_; }
    double timeout() const { return timeout_; }

    //- "no reply from packice at ENDPOINT within T s"
    std::string timeoutMessage() const;
};

} // namespace packice

#endif
