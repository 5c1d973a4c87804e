/*---------------------------------------------------------------------------*\
    packice coupling, OpenFOAM side: the motion function packiceMotion.
\*---------------------------------------------------------------------------*/

#include "packiceMotion.H"
#include "packiceMotionState.H"

#include "addToRunTimeSelectionTable.H"

namespace Foam
{
namespace solidBodyMotionFunctions
{

defineTypeNameAndDebug(packiceMotion, 0);
addToRunTimeSelectionTable(solidBodyMotionFunction, packiceMotion, dictionary);


packiceMotion::packiceMotion(const dictionary& SBMFCoeffs, const Time& runTime)
:
    solidBodyMotionFunction(SBMFCoeffs, runTime)
{
    read(SBMFCoeffs);
}


septernion packiceMotion::transformation() const
{
    const scalar t = time_.value();
    packiceMotionState& state = packiceMotionState::instance();
    state.countTransformation();
    const septernion TR(state.transformation(t));

    // A zone on packiceMotion without the function object would run
    // uncoupled, at rest: stop instead (the function object is constructed
    // before the first time step moves the mesh)
    if (!state.coupled() && time_.timeIndex() > time_.startTimeIndex())
    {
        FatalError.dontThrowExceptions();
        FatalErrorInFunction
            << "packiceMotion: no packiceCoupling function object is running"
            << " (check the functions and libs of controlDict): the hull would"
            << " not follow packice" << nl
            << exit(FatalError);
    }

    if (debug)
    {
        Info<< "packiceMotion: time " << t
            << (state.hasMotion() ? "" : " (no motion from packice yet: identity)")
            << " transformation " << TR << endl;
    }
    return TR;
}


bool packiceMotion::read(const dictionary& SBMFCoeffs)
{
    solidBodyMotionFunction::read(SBMFCoeffs);
    return true;
}

} // namespace solidBodyMotionFunctions
} // namespace Foam
