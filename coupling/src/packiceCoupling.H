/*---------------------------------------------------------------------------*\
    packice coupling, OpenFOAM side: the function object packiceCoupling.

    Talks to packice by ZeroMQ REQ/REP (coupling/PROTOCOL.md, version 1) from
    the master rank: hello when constructed, one step per time step (the
    hull's force and moment, the flow sampled at packice's points), goodbye
    at the end. packice's motion goes to the motion function packiceMotion
    through the shared packiceMotionState.

    Entries (see coupling/README.md):
        type        packiceCoupling;
        libs        ("/abs/path/coupling/lib/libpackiceCoupling.so");
        endpoint    "tcp://127.0.0.1:5555";   // string
        timeout     60;                       // s, for each reply
        patches     (hull);
        symmetry    y0;                       // none | y0
        zone        hullZone;                 // optional: else from dynamicMeshDict
        rho         rho;                      // as for forces (rhoInf + rhoInf ...)
        U           U;                        // optional
        alpha       alpha.water;              // optional
        p           p;                        // optional, for forces
        pRef        0;                        // optional, for forces

    Every failure (no peer, refuse, bad entry, timeout, stop with ok false)
    is a fatal error on every rank: the solver exits non-zero.
\*---------------------------------------------------------------------------*/

#ifndef functionObjects_packiceCoupling_H
#define functionObjects_packiceCoupling_H

#include "fvMeshFunctionObject.H"
#include "packiceForces.H"
#include "packiceProtocol.H"
#include "packiceSampler.H"

#include <memory>

namespace Foam
{
namespace functionObjects
{

class packiceCoupling
:
    public fvMeshFunctionObject
{
    // Settings
    string endpoint_;
    scalar timeout_;
    wordList patchNames_;
    word symmetry_;
    word zoneName_;
    word UName_;
    word alphaName_;

    // Parts
    autoPtr<packiceForces> forces_;
    autoPtr<packiceSampler> sampler_;
    std::unique_ptr<packice::Channel> channel_;   // master only

    // From packice
    pointField points_;
    scalarList probeZ_;
    scalar surfaceZMin_;
    scalar surfaceZMax_;
    label surfaceN_;
    word scene_;

    // State
    bool stopped_;
    bool goodbyeSent_;
    label nSteps_;

    // Timing (ms) of the last step
    scalar msForces_;
    scalar msSampling_;
    scalar msExchange_;
    scalar msTotalSampling_;
    scalar msTotalExchange_;

    //- Stop the solver: a fatal error that is not turned into a warning
    [[noreturn]] void fatal(const std::string& msg) const;

    //- The cellZone moved by packiceMotion
    word findZoneName(const dictionary& dict) const;

    void readSettings(const dictionary& dict);

    //- Master: hello and welcome. All ranks: the motion and the points
    void connect();

    //- Master's result of an exchange, scattered to all ranks
    struct Outcome
    {
        label status = 0;         // 0 motion, 1 stop ok, 2 failure
        string message;
        scalarList motion;        // 16 numbers
        pointField points;
        scalarList surface;       // z_min, z_max, n
    };

    void scatter(Outcome& o) const;

    void storeMotion(const scalarList& m) const;

    void setProbes();

    //- Combine the ranks' samples into velocity and surface_z (master)
    void combine
    (
        scalarList& velocity,
        scalarList& alphaProbes,
        std::vector<double>& vel,
        std::vector<double>& surfaceZ
    ) const;

    void sendGoodbye(const std::string& reason, const bool fatalOnError);

    packiceCoupling(const packiceCoupling&) = delete;
    void operator=(const packiceCoupling&) = delete;

public:

    TypeName("packiceCoupling");

    packiceCoupling(const word& name, const Time& runTime, const dictionary& dict);

    virtual ~packiceCoupling();

    virtual bool read(const dictionary& dict);

    virtual bool execute();

    virtual bool write();

    virtual bool end();
};

} // namespace functionObjects
} // namespace Foam

#endif
