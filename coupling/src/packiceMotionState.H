/*---------------------------------------------------------------------------*\
    packice coupling, OpenFOAM side: the shared coupling state.

    One instance per process (a function-local static in this library), shared
    by the function object packiceCoupling, which writes the motion packice
    sent, and the motion function packiceMotion, which reads it when the mesh
    moves. The library is loaded twice (controlDict `libs` and dynamicMeshDict
    `motionSolverLibs`); the dynamic loader maps one file once, so both see
    this one copy.

    The pose at time t (PROTOCOL.md):
        c(t) = centre + velocity (t - time_ref)
        a(t) = angles + angular_rates (t - time_ref)
        R(t) = Rz(a_yaw) Ry(a_pitch) Rx(a_roll)
        x(t) = c(t) + R(t) (x0 - centre0)
    and the identity until the first motion arrives.
\*---------------------------------------------------------------------------*/

#ifndef packiceMotionState_H
#define packiceMotionState_H

#include "packiceProtocol.H"

#include "septernion.H"
#include "tensor.H"
#include "point.H"
#include "vector.H"

namespace Foam
{

class packiceMotionState
{
    bool hasMotion_;
    packice::Motion motion_;
    label nUpdates_;
    bool coupled_;
    label nTransformations_;

    packiceMotionState();

public:

    //- The one instance of this process
    static packiceMotionState& instance();

    //- Store the motion of the latest reply
    void set(const packice::Motion& m);

    //- Forget the motion (back to the identity)
    void clear();

    bool hasMotion() const { return hasMotion_; }
    const packice::Motion& motion() const { return motion_; }

    //- How many motions were stored so far
    label nUpdates() const { return nUpdates_; }

    //- The function object says it is there (set at its construction)
    void setCoupled() { coupled_ = true; }
    bool coupled() const { return coupled_; }

    //- The motion function counts its calls (to detect a zone not on it)
    void countTransformation() { ++nTransformations_; }
    label nTransformations() const { return nTransformations_; }

    //- R = Rz(yaw) Ry(pitch) Rx(roll)
    static tensor rotation(const vector& rollPitchYaw);

    //- Centre c(t) and rotation R(t) of the formula (identity before a motion)
    void pose(const scalar t, vector& centre, tensor& R) const;

    //- x(t) for the rest position x0
    point transformPoint(const point& x0, const scalar t) const;

    //- The transformation as OpenFOAM's solid-body motion wants it:
    //  transformPoints(transformation(t), x0) = x(t)
    septernion transformation(const scalar t) const;
};

} // namespace Foam

#endif
