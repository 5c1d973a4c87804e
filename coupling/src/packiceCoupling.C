/*---------------------------------------------------------------------------*\
    packice coupling, OpenFOAM side: the function object packiceCoupling.
    See packiceCoupling.H and coupling/PROTOCOL.md.
\*---------------------------------------------------------------------------*/

#include "packiceCoupling.H"
#include "packiceMotionState.H"

#include "addToRunTimeSelectionTable.H"
#include "IOdictionary.H"
#include "pointIOField.H"
#include "points0MotionSolver.H"
#include "volFields.H"
#include "surfaceFields.H"

#include <chrono>
#include <cmath>
#include <limits>

namespace Foam
{
namespace functionObjects
{

defineTypeNameAndDebug(packiceCoupling, 0);
addToRunTimeSelectionTable(functionObject, packiceCoupling, dictionary);


namespace
{

const scalar nan = std::numeric_limits<scalar>::quiet_NaN();

typedef std::chrono::steady_clock Clock;

scalar msSince(const Clock::time_point& t0)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

packice::Vec3 toVec3(const vector& v)
{
    return packice::Vec3{{v.x(), v.y(), v.z()}};
}

//- Combine the ranks' samples: the first value that is not NaN
struct firstNumberOp
{
    void operator()(scalar& x, const scalar& y) const
    {
        if (std::isnan(x)) x = y;
    }
};

scalarList packMotion(const packice::Motion& m)
{
    scalarList s(16);
    s[0] = m.timeRef;
    for (int i = 0; i < 3; ++i)
    {
        s[1 + i] = m.centre0[i];
        s[4 + i] = m.centre[i];
        s[7 + i] = m.angles[i];
        s[10 + i] = m.velocity[i];
        s[13 + i] = m.angularRates[i];
    }
    return s;
}

packice::Motion unpackMotion(const scalarList& s)
{
    packice::Motion m;
    m.timeRef = s[0];
    for (int i = 0; i < 3; ++i)
    {
        m.centre0[i] = s[1 + i];
        m.centre[i] = s[4 + i];
        m.angles[i] = s[7 + i];
        m.velocity[i] = s[10 + i];
        m.angularRates[i] = s[13 + i];
    }
    return m;
}

pointField toPoints(const std::vector<double>& xyz)
{
    pointField p(label(xyz.size()/3));
    forAll(p, i)
    {
        p[i] = point(xyz[3*i], xyz[3*i + 1], xyz[3*i + 2]);
    }
    return p;
}

} // anonymous namespace


// * * * * * * * * * * * * * * * Private helpers  * * * * * * * * * * * * * //

void packiceCoupling::fatal(const std::string& msg) const
{
    // OpenFOAM turns the errors of a function object's construction into
    // warnings (and runs on uncoupled): never let that happen here
    FatalError.dontThrowExceptions();
    FatalIOError.dontThrowExceptions();
    FatalErrorInFunction
        << type() << " " << name() << ": " << msg.c_str() << nl
        << exit(FatalError);
    std::exit(1);   // not reached
}


word packiceCoupling::findZoneName(const dictionary& dict) const
{
    word zone;
    if (dict.readIfPresent("zone", zone))
    {
        return zone;
    }

    // The zone that dynamicMeshDict moves with packiceMotion
    autoPtr<IOdictionary> owned;
    const IOdictionary* dmd = nullptr;
    if (mesh_.foundObject<IOdictionary>("dynamicMeshDict"))
    {
        dmd = &mesh_.lookupObject<IOdictionary>("dynamicMeshDict");
    }
    else
    {
        IOobject io
        (
            "dynamicMeshDict",
            time_.constant(),
            mesh_,
            IOobject::MUST_READ,
            IOobject::NO_WRITE,
            false
        );
        if (!io.typeHeaderOk<IOdictionary>(false))
        {
            fatal("no entry 'zone' and no constant/dynamicMeshDict to find the moving cellZone in");
        }
        owned.reset(new IOdictionary(io));
        dmd = owned.get();
    }

    const word solver =
        dmd->found("solver")
      ? dmd->get<word>("solver")
      : dmd->lookupOrDefault<word>("motionSolver", word::null);

    wordList found;
    if (solver == "multiSolidBodyMotionSolver")
    {
        const dictionary& coeffs = dmd->optionalSubDict(solver + "Coeffs");
        for (const entry& e : coeffs)
        {
            if
            (
                e.isDict()
             && e.dict().lookupOrDefault<word>("solidBodyMotionFunction", word::null)
                == "packiceMotion"
            )
            {
                found.append(e.keyword());
            }
        }
    }
    else if (solver == "solidBody")
    {
        const dictionary& coeffs = dmd->optionalSubDict(solver + "Coeffs");
        if
        (
            coeffs.lookupOrDefault<word>("solidBodyMotionFunction", word::null)
         == "packiceMotion"
         && coeffs.found("cellZone")
        )
        {
            found.append(coeffs.get<word>("cellZone"));
        }
    }

    if (found.size() != 1)
    {
        fatal
        (
            "no entry 'zone', and dynamicMeshDict (solver " + solver + ") moves "
          + std::to_string(found.size()) + " cellZones with packiceMotion, not one:"
            " name the hull's cellZone with 'zone'"
        );
    }
    return found[0];
}


void packiceCoupling::readSettings(const dictionary& dict)
{
    endpoint_ = dict.lookupOrDefault<string>("endpoint", "tcp://127.0.0.1:5555");
    timeout_ = dict.lookupOrDefault<scalar>("timeout", 60);
    if (!(timeout_ > 0))
    {
        fatal("timeout must be positive (seconds)");
    }

    const wordRes patchRes(dict.get<wordRes>("patches"));
    const labelHashSet patchSet(mesh_.boundaryMesh().patchSet(patchRes));
    if (patchSet.empty())
    {
        fatal("no patch of the mesh matches the entry 'patches'");
    }
    patchNames_.clear();
    for (const label patchi : patchSet.sortedToc())
    {
        patchNames_.append(mesh_.boundaryMesh()[patchi].name());
    }

    symmetry_ = dict.lookupOrDefault<word>("symmetry", "none");
    if (symmetry_ != "none" && symmetry_ != "y0")
    {
        fatal("symmetry must be none or y0, not " + symmetry_);
    }

    UName_ = dict.lookupOrDefault<word>("U", "U");
    alphaName_ = dict.lookupOrDefault<word>("alpha", "alpha.water");
    zoneName_ = findZoneName(dict);

    // The forces, about the CFD-frame origin
    dictionary fd(dict);
    fd.remove("coordinateSystem");
    fd.remove("origin");
    fd.set("CofR", point::zero);
    fd.set("writeFields", false);
    forces_.reset(new packiceForces(name() + ".forces", time_, fd));
}


void packiceCoupling::scatter(Outcome& o) const
{
    Pstream::scatter(o.status);
    Pstream::scatter(o.message);
    Pstream::scatter(o.motion);
    Pstream::scatter(o.points);
    Pstream::scatter(o.surface);
}


void packiceCoupling::storeMotion(const scalarList& m) const
{
    if (m.size() == 16)
    {
        packiceMotionState::instance().set(unpackMotion(m));
    }
}


void packiceCoupling::setProbes()
{
    probeZ_.clear();
    if (surfaceN_ <= 0)
    {
        return;
    }
    probeZ_.setSize(surfaceN_);
    if (surfaceN_ == 1)
    {
        probeZ_[0] = surfaceZMin_;
        return;
    }
    forAll(probeZ_, k)
    {
        probeZ_[k] = surfaceZMin_ + (surfaceZMax_ - surfaceZMin_)*scalar(k)/scalar(surfaceN_ - 1);
    }
}


void packiceCoupling::connect()
{
    const label zonei = mesh_.cellZones().findZoneID(zoneName_);
    if (zonei < 0)
    {
        fatal
        (
            "no cellZone " + zoneName_ + " in the mesh (zones: "
          + [&]{ std::string s; for (const word& w : mesh_.cellZones().names()) s += " " + w; return s; }()
          + " )"
        );
    }
    const labelList& zoneCells = mesh_.cellZones()[zonei];

    // The zone at rest: the motion solver's points0 where there are some
    pointField p0;
    {
        const bool t1 = FatalError.throwExceptions();
        const bool t2 = FatalIOError.throwExceptions();
        try
        {
            pointIOField pio(points0MotionSolver::points0IO(mesh_));
            if (pio.size() == mesh_.nPoints())
            {
                p0.transfer(pio);
            }
        }
        catch (const Foam::error&)
        {}
        FatalError.throwExceptions(t1);
        FatalIOError.throwExceptions(t2);
        FatalError.dontThrowExceptions();
        FatalIOError.dontThrowExceptions();
    }
    const pointField& pts = p0.size() ? p0 : mesh_.points();

    point zmin(point::uniform(VGREAT));
    point zmax(point::uniform(-VGREAT));
    for (const label celli : zoneCells)
    {
        for (const label pointi : mesh_.cellPoints()[celli])
        {
            zmin = min(zmin, pts[pointi]);
            zmax = max(zmax, pts[pointi]);
        }
    }
    reduce(zmin, minOp<point>());
    reduce(zmax, maxOp<point>());
    if (returnReduce(zoneCells.size(), sumOp<label>()) == 0)
    {
        fatal("cellZone " + zoneName_ + " has no cells");
    }
    const boundBox& domain = mesh_.bounds();

    sampler_.reset(new packiceSampler(mesh_, zoneCells, p0));

    Outcome o;
    if (Pstream::master())
    {
        try
        {
            channel_.reset(new packice::Channel(endpoint_, timeout_));

            packice::Hello h;
            h.solver = time_.controlDict().lookupOrDefault<word>("application", "unknown");
            h.openfoam = std::to_string(OPENFOAM);
            h.ranks = Pstream::nProcs();
            for (const word& w : patchNames_) h.patches.push_back(w);
            h.symmetry = symmetry_;
            h.time = time_.value();
            h.index = time_.timeIndex();
            h.domainMin = toVec3(domain.min());
            h.domainMax = toVec3(domain.max());
            h.zoneMin = toVec3(zmin);
            h.zoneMax = toVec3(zmax);

            const packice::Reply r = packice::decode
            (
                channel_->request(packice::encode(h)),
                {"welcome", "refuse"}
            );
            if (r.type == "refuse")
            {
                o.status = 2;
                o.message = "packice refused the coupling: " + r.reason;
            }
            else
            {
                o.motion = packMotion(r.motion);
                o.points = toPoints(r.points);
                o.surface.setSize(3);
                o.surface[0] = r.surfaceZMin;
                o.surface[1] = r.surfaceZMax;
                o.surface[2] = r.hasSurface ? r.surfaceN : 0;
                o.message = r.scene;
            }
        }
        catch (const packice::TimeoutError& e)
        {
            o.status = 2;
            o.message = e.what();
        }
        catch (const std::exception& e)
        {
            o.status = 2;
            o.message = "hello to packice at " + endpoint_ + " failed: " + e.what();
        }
    }
    scatter(o);
    if (o.status != 0)
    {
        fatal(o.message);
    }

    packiceMotionState::instance().setCoupled();
    storeMotion(o.motion);
    points_ = o.points;
    scene_ = o.message;
    surfaceZMin_ = o.surface[0];
    surfaceZMax_ = o.surface[1];
    surfaceN_ = label(o.surface[2]);
    setProbes();

    Info<< type() << " " << name() << ": coupled to packice at " << endpoint_.c_str()
        << " (scene " << scene_ << "), " << Pstream::nProcs() << " rank(s)" << nl
        << "    patches " << flatOutput(patchNames_) << ", symmetry " << symmetry_
        << ", zone " << zoneName_ << " " << zmin << " " << zmax << nl
        << "    " << points_.size() << " points, surface probes " << surfaceN_
        << " from z = " << surfaceZMin_ << " to " << surfaceZMax_ << nl;
    if (surfaceN_ <= 0)
    {
        Info<< "    (the welcome has no surface: surface_z will be NaN)" << nl;
    }
    Info<< endl;
}


void packiceCoupling::combine
(
    scalarList& velocity,
    scalarList& alphaProbes,
    std::vector<double>& vel,
    std::vector<double>& surfaceZ
) const
{
    const label n = points_.size();
    const label nz = n ? alphaProbes.size()/n : 0;
    vel.assign(velocity.begin(), velocity.end());
    surfaceZ.assign(n, nan);

    for (label i = 0; i < n; ++i)
    {
        if (std::isnan(vel[3*i]))
        {
            continue;   // no calculated cell holds the point: all NaN
        }
        if (nz == 0)
        {
            continue;
        }
        // The lowest crossing of alpha = 0.5 among the probes that were found
        bool any = false;
        bool allWater = true;
        scalar zPrev = 0, aPrev = 0;
        bool havePrev = false;
        scalar zs = nan;
        for (label k = 0; k < nz; ++k)
        {
            const scalar a = alphaProbes[i*nz + k];
            if (std::isnan(a)) continue;
            any = true;
            const scalar z = probeZ_[k];
            if (havePrev && ((aPrev >= 0.5) != (a >= 0.5)))
            {
                zs = zPrev + (0.5 - aPrev)*(z - zPrev)/(a - aPrev);
                break;
            }
            allWater = allWater && (a >= 0.5);
            zPrev = z;
            aPrev = a;
            havePrev = true;
        }
        if (std::isnan(zs) && any)
        {
            zs = allWater ? surfaceZMax_ : surfaceZMin_;
        }
        surfaceZ[i] = zs;
    }
}


void packiceCoupling::sendGoodbye(const std::string& reason, const bool fatalOnError)
{
    goodbyeSent_ = true;
    Outcome o;
    if (Pstream::master() && channel_)
    {
        try
        {
            packice::Goodbye g;
            g.time = time_.value();
            g.reason = reason;
            packice::decode(channel_->request(packice::encode(g)), {"goodbye"});
        }
        catch (const std::exception& e)
        {
            o.status = 2;
            o.message = std::string("goodbye: ") + e.what();
        }
    }
    if (fatalOnError)
    {
        Pstream::scatter(o.status);
        Pstream::scatter(o.message);
        if (o.status != 0)
        {
            fatal(o.message);
        }
    }
    else if (o.status != 0)
    {
        WarningInFunction << type() << " " << name() << ": " << o.message.c_str() << endl;
    }
    Info<< type() << " " << name() << ": goodbye (" << reason.c_str() << ") after "
        << nSteps_ << " steps" << endl;
}


// * * * * * * * * * * * * * * * * Constructor  * * * * * * * * * * * * * * //

packiceCoupling::packiceCoupling
(
    const word& name,
    const Time& runTime,
    const dictionary& dict
)
:
    fvMeshFunctionObject(name, runTime, dict),
    endpoint_(),
    timeout_(60),
    patchNames_(),
    symmetry_("none"),
    zoneName_(),
    UName_("U"),
    alphaName_("alpha.water"),
    forces_(),
    sampler_(),
    channel_(),
    points_(),
    probeZ_(),
    surfaceZMin_(0),
    surfaceZMax_(0),
    surfaceN_(0),
    scene_(),
    stopped_(false),
    goodbyeSent_(false),
    nSteps_(0),
    msForces_(0),
    msSampling_(0),
    msExchange_(0),
    msTotalSampling_(0),
    msTotalExchange_(0)
{
    // Any error from here on stops the solver, whatever OpenFOAM would do
    FatalError.dontThrowExceptions();
    FatalIOError.dontThrowExceptions();

    fvMeshFunctionObject::read(dict);
    readSettings(dict);
    connect();
}


packiceCoupling::~packiceCoupling()
{
    // A run that ended without end() (nor stop, nor failure): say goodbye
    if (!stopped_ && !goodbyeSent_ && channel_)
    {
        try
        {
            sendGoodbye("solver ended", false);
        }
        catch (...)
        {}
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool packiceCoupling::read(const dictionary& dict)
{
    fvMeshFunctionObject::read(dict);
    // The coupling's settings are those of its construction: packice was
    // told them in the hello
    return true;
}


bool packiceCoupling::execute()
{
    if (stopped_ || goodbyeSent_)
    {
        return true;
    }
    FatalError.dontThrowExceptions();
    FatalIOError.dontThrowExceptions();
    ++nSteps_;

    // Forces, summed over the ranks
    Clock::time_point t0 = Clock::now();
    forces_->calcForcesMoment();
    msForces_ = msSince(t0);

    // Sampling: each rank its own cells, the master combines
    t0 = Clock::now();
    const volVectorField& U = mesh_.lookupObject<volVectorField>(UName_);
    const volScalarField* alpha =
        (surfaceN_ > 0 && mesh_.foundObject<volScalarField>(alphaName_))
      ? &mesh_.lookupObject<volScalarField>(alphaName_)
      : nullptr;
    if (surfaceN_ > 0 && !alpha && nSteps_ == 1)
    {
        WarningInFunction
            << type() << " " << name() << ": no field " << alphaName_
            << ": surface_z is NaN" << endl;
    }
    scalarList velocity;
    scalarList alphaPoints;
    scalarList alphaProbes;
    sampler_->sample(points_, probeZ_, U, alpha, velocity, alphaPoints, alphaProbes);
    if (Pstream::parRun())
    {
        Pstream::listCombineGather(velocity, firstNumberOp());
        Pstream::listCombineGather(alphaPoints, firstNumberOp());
        Pstream::listCombineGather(alphaProbes, firstNumberOp());
    }
    if (!alpha)
    {
        alphaProbes.clear();
    }
    packice::Step s;
    label nFound = 0;
    if (Pstream::master())
    {
        combine(velocity, alphaProbes, s.velocity, s.surfaceZ);
        s.alpha.assign(alphaPoints.begin(), alphaPoints.end());
        for (const double& z : s.surfaceZ) nFound += std::isnan(z) ? 0 : 1;
    }
    msSampling_ = msSince(t0);

    // The area-weighted centroid of the patches' faces, where the mesh has
    // them now (the optional hull_centroid: packice checks the motion)
    vector centroid(Zero);
    scalar centroidArea = 0;
    for (const label patchi : forces_->patchSet())
    {
        const scalarField& magSf = mesh_.magSf().boundaryField()[patchi];
        centroid += sum(mesh_.Cf().boundaryField()[patchi]*magSf);
        centroidArea += sum(magSf);
    }
    reduce(centroid, sumOp<vector>());
    reduce(centroidArea, sumOp<scalar>());
    if (centroidArea > 0)
    {
        centroid /= centroidArea;
    }

    // Exchange
    t0 = Clock::now();
    const label index = time_.timeIndex();
    Outcome o;
    if (Pstream::master())
    {
        try
        {
            s.index = index;
            s.time = time_.value();
            s.dt = time_.deltaTValue();
            // execute() runs in the next Time::run(), after this step's write(), and
            // writeTime() is reset only by the next ++runTime
            s.written = time_.writeTime();
            s.forcePressure = toVec3(forces_->pressureForce());
            s.forceViscous = toVec3(forces_->viscousForce());
            s.momentPressure = toVec3(forces_->pressureMoment());
            s.momentViscous = toVec3(forces_->viscousMoment());
            s.hasHullCentroid = centroidArea > 0;
            s.hullCentroid = toVec3(centroid);

            const packice::Reply r = packice::decode
            (
                channel_->request(packice::encode(s)),
                {"motion", "stop"}
            );
            if (r.type == "stop")
            {
                o.status = r.ok ? 1 : 2;
                o.message = r.ok ? r.reason : "packice stopped the run: " + r.reason;
            }
            else if (r.index != index)
            {
                o.status = 2;
                o.message =
                    "packice answered step " + std::to_string(index)
                  + " with the motion of step " + std::to_string(r.index);
            }
            else
            {
                o.motion = packMotion(r.motion);
                o.points = toPoints(r.points);
            }
        }
        catch (const packice::TimeoutError& e)
        {
            o.status = 2;
            o.message = e.what();
        }
        catch (const std::exception& e)
        {
            o.status = 2;
            o.message = "step " + std::to_string(index) + " with packice at "
              + endpoint_ + " failed: " + e.what();
        }
    }
    scatter(o);
    msExchange_ = msSince(t0);
    msTotalSampling_ += msSampling_;
    msTotalExchange_ += msExchange_;

    if (o.status == 2)
    {
        fatal(o.message);
    }

    Log << type() << " " << name() << ": step " << index << " t = " << time_.value()
        << ": Fp " << forces_->pressureForce() << " Fv " << forces_->viscousForce()
        << nl << "    " << points_.size() << " points";
    if (Pstream::master()) Log << " (" << nFound << " sampled)";
    const packiceSampler::Counters& sc = sampler_->counters();
    Log << ", forces " << msForces_ << " ms, sampling " << msSampling_
        << " ms (point fields " << sc.msFields << ", grids " << sc.msGeometry
        << (sc.restFrame ? " (zone at rest)" : "")
        << ", search " << sc.msSearch << "; " << sc.lookups << " lookups, "
        << sc.tetHits << " in a known tet, " << sc.walks << " by walks, "
        << sc.gridSearches << " grid searches, " << sc.tets << " tets)"
        << ", exchange " << msExchange_ << " ms" << endl;

    if (nSteps_ == 2 && packiceMotionState::instance().nTransformations() == 0)
    {
        WarningInFunction
            << type() << " " << name() << ": the motion function packiceMotion"
            << " has not been called: zone " << zoneName_ << " does not follow"
            << " packice (dynamicMeshDict: solidBodyMotionFunction packiceMotion)"
            << endl;
    }

    if (o.status == 1)
    {
        stopped_ = true;
        Info<< type() << " " << name() << ": packice stops the run: "
            << o.message.c_str() << "; writing and ending" << endl;
        const_cast<Time&>(time_).writeAndEnd();
        return true;
    }

    storeMotion(o.motion);
    points_ = o.points;
    return true;
}


bool packiceCoupling::write()
{
    return true;
}


bool packiceCoupling::end()
{
    if (!stopped_ && !goodbyeSent_)
    {
        sendGoodbye("end time reached", true);
    }
    if (nSteps_)
    {
        Info<< type() << " " << name() << ": mean per step: sampling "
            << msTotalSampling_/nSteps_ << " ms, exchange "
            << msTotalExchange_/nSteps_ << " ms" << endl;
    }
    return true;
}

} // namespace functionObjects
} // namespace Foam
