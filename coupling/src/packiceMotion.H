/*---------------------------------------------------------------------------*\
    packice coupling, OpenFOAM side: the motion function packiceMotion.

    A solidBodyMotionFunction (for solidBody or multiSolidBodyMotionSolver)
    whose transformation() is the pose that packice sent last, evaluated at
    the mesh's current time by the motion formula of PROTOCOL.md; the
    identity before any reply. It has no entries of its own:

        hullZone
        {
            solidBodyMotionFunction packiceMotion;
        }
\*---------------------------------------------------------------------------*/

#ifndef packiceMotion_H
#define packiceMotion_H

#include "solidBodyMotionFunction.H"

namespace Foam
{
namespace solidBodyMotionFunctions
{

class packiceMotion
:
    public solidBodyMotionFunction
{
public:

    TypeName("packiceMotion");

    packiceMotion(const dictionary& SBMFCoeffs, const Time& runTime);

    virtual autoPtr<solidBodyMotionFunction> clone() const
    {
        return autoPtr<solidBodyMotionFunction>
        (
            new packiceMotion(SBMFCoeffs_, time_)
        );
    }

    virtual ~packiceMotion() = default;

    virtual septernion transformation() const;

    virtual bool read(const dictionary& SBMFCoeffs);
};

} // namespace solidBodyMotionFunctions
} // namespace Foam

#endif
