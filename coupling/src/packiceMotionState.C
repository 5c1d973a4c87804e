/*---------------------------------------------------------------------------*\
    packice coupling, OpenFOAM side: the shared coupling state.
\*---------------------------------------------------------------------------*/

#include "packiceMotionState.H"

#include "quaternion.H"

#include <cmath>

namespace Foam
{

namespace
{
vector toVector(const packice::Vec3& v)
{
    return vector(v[0], v[1], v[2]);
}
}


packiceMotionState::packiceMotionState()
:
    hasMotion_(false),
    motion_(),
    nUpdates_(0),
    coupled_(false),
    nTransformations_(0)
{}


packiceMotionState& packiceMotionState::instance()
{
    static packiceMotionState state;
    return state;
}


void packiceMotionState::set(const packice::Motion& m)
{
    motion_ = m;
    hasMotion_ = true;
    ++nUpdates_;
}


void packiceMotionState::clear()
{
    hasMotion_ = false;
    motion_ = packice::Motion();
}


tensor packiceMotionState::rotation(const vector& a)
{
    const scalar cr = std::cos(a.x()), sr = std::sin(a.x());
    const scalar cp = std::cos(a.y()), sp = std::sin(a.y());
    const scalar cy = std::cos(a.z()), sy = std::sin(a.z());

    const tensor Rx(1, 0, 0,  0, cr, -sr,  0, sr, cr);
    const tensor Ry(cp, 0, sp,  0, 1, 0,  -sp, 0, cp);
    const tensor Rz(cy, -sy, 0,  sy, cy, 0,  0, 0, 1);

    return (Rz & Ry) & Rx;
}


void packiceMotionState::pose(const scalar t, vector& centre, tensor& R) const
{
    if (!hasMotion_)
    {
        centre = Zero;
        R = tensor::I;
        return;
    }
    const scalar dt = t - motion_.timeRef;
    centre = toVector(motion_.centre) + dt*toVector(motion_.velocity);
    R = rotation(toVector(motion_.angles) + dt*toVector(motion_.angularRates));
}


point packiceMotionState::transformPoint(const point& x0, const scalar t) const
{
    if (!hasMotion_)
    {
        return x0;
    }
    vector c;
    tensor R;
    pose(t, c, R);
    return c + (R & (x0 - toVector(motion_.centre0)));
}


septernion packiceMotionState::transformation(const scalar t) const
{
    if (!hasMotion_)
    {
        return septernion::I;
    }
    vector c;
    tensor R;
    pose(t, c, R);
    const vector c0(toVector(motion_.centre0));

    // septernion(v) maps x to x - v; a product applies its right factor
    // first: x0 -> x0 - c0 -> R (x0 - c0) -> c + R (x0 - c0)
    return septernion(-c)*quaternion(R)*septernion(c0);
}

} // namespace Foam
