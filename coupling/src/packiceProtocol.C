/*---------------------------------------------------------------------------*\
    packice coupling, OpenFOAM side: the protocol codec and transport.
    See packiceProtocol.H and coupling/PROTOCOL.md.
\*---------------------------------------------------------------------------*/

#include "packiceProtocol.H"

#include <nlohmann/json.hpp>
#include <zmq.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>

namespace packice
{

const char* const frameConvention =
    "x-forward y-port z-up; origin AP, centreline, calm waterline";
const char* const unitsConvention = "SI";

using json = nlohmann::json;

namespace
{

bool hostIsLittleEndian()
{
    const std::uint16_t one = 1;
    unsigned char c;
    std::memcpy(&c, &one, 1);
    return c == 1;
}

//- Doubles to little-endian bytes
std::string toBytes(const std::vector<double>& v)
{
    std::string s(8*v.size(), '\0');
    if (v.empty()) return s;
    std::memcpy(&s[0], v.data(), s.size());
    if (!hostIsLittleEndian())
    {
        for (std::size_t i = 0; i < v.size(); ++i)
        {
            for (int b = 0; b < 4; ++b) std::swap(s[8*i + b], s[8*i + 7 - b]);
        }
    }
    return s;
}

std::vector<double> fromBytes(const std::string& s)
{
    std::vector<double> v(s.size()/8);
    if (v.empty()) return v;
    std::string t(s);
    if (!hostIsLittleEndian())
    {
        for (std::size_t i = 0; i < v.size(); ++i)
        {
            for (int b = 0; b < 4; ++b) std::swap(t[8*i + b], t[8*i + 7 - b]);
        }
    }
    std::memcpy(v.data(), t.data(), 8*v.size());
    return v;
}

//- A finite number as JSON; NaN/inf have no JSON form and become null
json num(double x)
{
    if (std::isfinite(x)) return json(x);
    return json(nullptr);
}

json vec(const Vec3& v)
{
    return json::array({num(v[0]), num(v[1]), num(v[2])});
}

json arrayEntry(const std::string& name, std::size_t rows, int cols)
{
    json shape = json::array();
    shape.push_back(rows);
    if (cols > 0) shape.push_back(cols);
    return json{{"name", name}, {"shape", shape}};
}

json base(const char* type)
{
    json h = json::object();
    h["type"] = type;
    h["protocol"] = protocolVersion;
    return h;
}

std::string dump(const json& h)
{
    // Shortest representation that round-trips binary64 (at most 17 digits)
    return h.dump(-1, ' ', false, json::error_handler_t::replace);
}

[[noreturn]] void bad(const std::string& what, const std::string& header)
{
    std::string h = header.size() > 400 ? header.substr(0, 400) + "..." : header;
    throw ProtocolError(what + " (header: " + h + ")");
}

double getNumber(const json& h, const char* key, const std::string& text)
{
    auto it = h.find(key);
    if (it == h.end() || !it->is_number())
    {
        bad(std::string("entry '") + key + "' missing or not a number", text);
    }
    return it->get<double>();
}

Vec3 getVec3(const json& h, const char* key, const std::string& text)
{
    auto it = h.find(key);
    if (it == h.end() || !it->is_array() || it->size() != 3)
    {
        bad(std::string("entry '") + key + "' missing or not a list of 3 numbers", text);
    }
    Vec3 v;
    for (int i = 0; i < 3; ++i)
    {
        if (!(*it)[i].is_number())
        {
            bad(std::string("entry '") + key + "' has a non-number", text);
        }
        v[i] = (*it)[i].get<double>();
    }
    return v;
}

std::string getString(const json& h, const char* key, const std::string& text)
{
    auto it = h.find(key);
    if (it == h.end() || !it->is_string())
    {
        bad(std::string("entry '") + key + "' missing or not a string", text);
    }
    return it->get<std::string>();
}

Motion getMotion(const json& h, const std::string& text)
{
    auto it = h.find("motion");
    if (it == h.end() || !it->is_object())
    {
        bad("entry 'motion' missing or not an object", text);
    }
    const json& m = *it;
    Motion r;
    r.timeRef = getNumber(m, "time_ref", text);
    r.centre0 = getVec3(m, "centre0", text);
    r.centre = getVec3(m, "centre", text);
    r.angles = getVec3(m, "angles", text);
    r.velocity = getVec3(m, "velocity", text);
    r.angularRates = getVec3(m, "angular_rates", text);
    return r;
}

} // anonymous namespace


Frames encode(const Hello& m)
{
    json h = base("hello");
    h["units"] = unitsConvention;
    h["frame"] = frameConvention;
    h["solver"] = m.solver;
    h["openfoam"] = m.openfoam;
    h["ranks"] = m.ranks;
    h["patches"] = m.patches;
    h["symmetry"] = m.symmetry;
    h["time"] = num(m.time);
    h["index"] = m.index;
    h["domain_min"] = vec(m.domainMin);
    h["domain_max"] = vec(m.domainMax);
    h["zone_min"] = vec(m.zoneMin);
    h["zone_max"] = vec(m.zoneMax);
    return Frames{dump(h)};
}


Frames encode(const Step& m)
{
    const std::size_t n = m.surfaceZ.size();
    if (m.velocity.size() != 3*n)
    {
        throw ProtocolError("step: velocity has not 3 values per surface_z value");
    }
    if (m.alpha.size() != n)
    {
        throw ProtocolError("step: alpha has not one value per surface_z value");
    }
    json h = base("step");
    h["index"] = m.index;
    h["time"] = num(m.time);
    h["dt"] = num(m.dt);
    if (m.written)
    {
        h["written"] = true;
    }
    h["force_pressure"] = vec(m.forcePressure);
    h["force_viscous"] = vec(m.forceViscous);
    h["moment_pressure"] = vec(m.momentPressure);
    h["moment_viscous"] = vec(m.momentViscous);
    if (m.hasHullCentroid)
    {
        h["hull_centroid"] = vec(m.hullCentroid);
    }
    h["arrays"] = json::array
    ({
        arrayEntry("velocity", n, 3),
        arrayEntry("surface_z", n, 0),
        arrayEntry("alpha", n, 0)
    });
    return Frames{dump(h), toBytes(m.velocity), toBytes(m.surfaceZ), toBytes(m.alpha)};
}


Frames encode(const Goodbye& m)
{
    json h = base("goodbye");
    h["time"] = num(m.time);
    h["reason"] = m.reason;
    return Frames{dump(h)};
}


Reply decode(const Frames& frames, const std::vector<std::string>& expected)
{
    if (frames.empty())
    {
        throw ProtocolError("empty message");
    }
    Reply r;
    r.header = frames[0];
    const std::string& text = r.header;

    json h;
    try
    {
        h = json::parse(text);
    }
    catch (const std::exception& e)
    {
        bad(std::string("header is not JSON: ") + e.what(), text);
    }
    if (!h.is_object())
    {
        bad("header is not a JSON object", text);
    }

    r.type = getString(h, "type", text);

    bool known = false;
    for (const auto& e : expected) known = known || (e == r.type);
    if (!known)
    {
        std::string list;
        for (const auto& e : expected) list += (list.empty() ? "" : " or ") + e;
        bad("reply of type '" + r.type + "' where " + list + " was expected", text);
    }

    if (r.type == "refuse")
    {
        // A refuse is read whatever its protocol number: its reason says why
        auto it = h.find("reason");
        r.reason = (it != h.end() && it->is_string()) ? it->get<std::string>() : "(no reason given)";
        return r;
    }

    auto pit = h.find("protocol");
    if (pit == h.end() || !pit->is_number_integer() || pit->get<long>() != protocolVersion)
    {
        bad("reply not of protocol version " + std::to_string(protocolVersion), text);
    }

    if (r.type == "welcome")
    {
        const std::string units = getString(h, "units", text);
        const std::string frame = getString(h, "frame", text);
        if (units != unitsConvention)
        {
            bad("welcome with units '" + units + "', OpenFOAM side uses '" + unitsConvention + "'", text);
        }
        if (frame != frameConvention)
        {
            bad("welcome with frame '" + frame + "', OpenFOAM side uses '" + frameConvention + "'", text);
        }
        auto sit = h.find("scene");
        if (sit != h.end() && sit->is_string()) r.scene = sit->get<std::string>();
        auto sf = h.find("surface");
        if (sf != h.end() && sf->is_object())
        {
            r.hasSurface = true;
            r.surfaceZMin = getNumber(*sf, "z_min", text);
            r.surfaceZMax = getNumber(*sf, "z_max", text);
            const double n = getNumber(*sf, "n", text);
            if (n < 0 || n != std::floor(n) || n > 100000)
            {
                bad("surface.n is not a count", text);
            }
            r.surfaceN = int(n);
        }
        r.motion = getMotion(h, text);
        r.hasMotion = true;
    }
    else if (r.type == "motion")
    {
        r.index = long(getNumber(h, "index", text));
        r.motion = getMotion(h, text);
        r.hasMotion = true;
    }
    else if (r.type == "stop")
    {
        auto it = h.find("ok");
        if (it == h.end() || !it->is_boolean())
        {
            bad("stop without a boolean 'ok'", text);
        }
        r.ok = it->get<bool>();
        auto rit = h.find("reason");
        r.reason = (rit != h.end() && rit->is_string()) ? rit->get<std::string>() : "";
    }

    // Arrays
    std::size_t nArrays = 0;
    auto ait = h.find("arrays");
    if (ait != h.end())
    {
        if (!ait->is_array())
        {
            bad("'arrays' is not a list", text);
        }
        nArrays = ait->size();
    }
    if (frames.size() != 1 + nArrays)
    {
        bad("header lists " + std::to_string(nArrays) + " arrays but "
          + std::to_string(frames.size() - 1) + " array frames came", text);
    }
    for (std::size_t a = 0; a < nArrays; ++a)
    {
        const json& e = (*ait)[a];
        if (!e.is_object()) bad("an 'arrays' entry is not an object", text);
        const std::string name = getString(e, "name", text);
        auto shp = e.find("shape");
        if (shp == e.end() || !shp->is_array() || shp->empty() || shp->size() > 2)
        {
            bad("array '" + name + "' without a shape [rows] or [rows, cols]", text);
        }
        std::size_t count = 1;
        std::vector<std::size_t> shape;
        for (const auto& d : *shp)
        {
            if (!d.is_number_integer() || d.get<long long>() < 0)
            {
                bad("array '" + name + "' has a bad shape", text);
            }
            shape.push_back(d.get<std::size_t>());
            count *= shape.back();
        }
        const std::string& bytes = frames[1 + a];
        if (bytes.size() != 8*count)
        {
            bad("array '" + name + "' frame has " + std::to_string(bytes.size())
              + " bytes, its shape needs " + std::to_string(8*count), text);
        }
        if (name == "points")
        {
            if (shape.size() != 2 || shape[1] != 3)
            {
                bad("array 'points' is not of shape [m, 3]", text);
            }
            r.points = fromBytes(bytes);
            r.hasPoints = true;
        }
        // other arrays: ignored (forward compatible)
    }

    if ((r.type == "welcome" || r.type == "motion") && !r.hasPoints)
    {
        // No points asked: an empty set
        r.hasPoints = true;
        r.points.clear();
    }
    return r;
}


// * * * * * * * * * * * * * * * * Channel  * * * * * * * * * * * * * * * * //

namespace
{

std::string zmqError(const char* what)
{
    return std::string(what) + ": " + zmq_strerror(zmq_errno());
}

std::string formatSeconds(double t)
{
    std::ostringstream os;
    os << t;
    return os.str();
}

} // anonymous namespace


Channel::Channel(const std::string& endpoint, double timeoutSeconds)
:
    context_(nullptr),
    socket_(nullptr),
    endpoint_(endpoint),
    timeout_(timeoutSeconds)
{
    if (!(timeoutSeconds > 0))
    {
        throw ProtocolError("timeout must be positive, not " + formatSeconds(timeoutSeconds));
    }
    context_ = zmq_ctx_new();
    if (!context_) throw ProtocolError(zmqError("zmq_ctx_new"));
    socket_ = zmq_socket(context_, ZMQ_REQ);
    if (!socket_)
    {
        zmq_ctx_term(context_);
        throw ProtocolError(zmqError("zmq_socket"));
    }
    const int linger = 0;
    const double ms = timeoutSeconds*1000.0;
    const int timeoutMs = ms > 2.0e9 ? 2000000000 : int(std::ceil(ms));
    zmq_setsockopt(socket_, ZMQ_LINGER, &linger, sizeof(linger));
    zmq_setsockopt(socket_, ZMQ_RCVTIMEO, &timeoutMs, sizeof(timeoutMs));
    zmq_setsockopt(socket_, ZMQ_SNDTIMEO, &timeoutMs, sizeof(timeoutMs));
    if (zmq_connect(socket_, endpoint.c_str()) != 0)
    {
        const std::string err = zmqError(("cannot connect to " + endpoint).c_str());
        zmq_close(socket_);
        zmq_ctx_term(context_);
        throw ProtocolError(err);
    }
}


Channel::~Channel()
{
    if (socket_) zmq_close(socket_);
    if (context_) zmq_ctx_term(context_);
}


std::string Channel::timeoutMessage() const
{
    return "no reply from packice at " + endpoint_ + " within " + formatSeconds(timeout_) + " s";
}


Frames Channel::request(const Frames& frames)
{
    for (std::size_t i = 0; i < frames.size(); ++i)
    {
        const int flags = (i + 1 < frames.size()) ? ZMQ_SNDMORE : 0;
        int rc;
        do
        {
            rc = zmq_send(socket_, frames[i].data(), frames[i].size(), flags);
        } while (rc < 0 && zmq_errno() == EINTR);
        if (rc < 0)
        {
            if (zmq_errno() == EAGAIN) throw TimeoutError(timeoutMessage());
            throw ProtocolError(zmqError("zmq_send"));
        }
    }

    Frames reply;
    while (true)
    {
        zmq_msg_t msg;
        zmq_msg_init(&msg);
        int rc;
        do
        {
            rc = zmq_msg_recv(&msg, socket_, 0);
        } while (rc < 0 && zmq_errno() == EINTR);
        if (rc < 0)
        {
            const int err = zmq_errno();
            zmq_msg_close(&msg);
            if (err == EAGAIN) throw TimeoutError(timeoutMessage());
            throw ProtocolError(zmqError("zmq_msg_recv"));
        }
        reply.emplace_back(static_cast<const char*>(zmq_msg_data(&msg)), zmq_msg_size(&msg));
        const bool more = zmq_msg_more(&msg);
        zmq_msg_close(&msg);
        if (!more) break;
    }
    return reply;
}

} // namespace packice
