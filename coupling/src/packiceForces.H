/*---------------------------------------------------------------------------*\
    packice coupling, OpenFOAM side: the hull force and moment.

    OpenFOAM's own `forces` function object, used as a calculator: the
    pressure (normal) and viscous (tangential) parts of the force on the
    patches and their moments about CofR, summed over all ranks by
    calcForcesMoment(). This class only makes those sums readable.
\*---------------------------------------------------------------------------*/

#ifndef packiceForces_H
#define packiceForces_H

#include "forces.H"

namespace Foam
{

class packiceForces
:
    public functionObjects::forces
{
public:

    packiceForces(const word& name, const Time& runTime, const dictionary& dict)
    :
        functionObjects::forces(name, runTime, dict)
    {}

    //- After calcForcesMoment(): pressure part (incl. pRef handling of forces)
    vector pressureForce() const { return sum(force_[0]); }
    vector viscousForce() const { return sum(force_[1]); }
    vector porousForce() const { return sum(force_[2]); }
    vector pressureMoment() const { return sum(moment_[0]); }
    vector viscousMoment() const { return sum(moment_[1]); }
    vector porousMoment() const { return sum(moment_[2]); }

    //- The patches the forces are integrated over (all ranks agree)
    const labelHashSet& patchSet() const { return patchSet_; }
};

} // namespace Foam

#endif
