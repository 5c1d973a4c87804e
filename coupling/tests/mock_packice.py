#!/usr/bin/env python3
"""A mock packice: the OpenFOAM side's own test peer (coupling/PROTOCOL.md, version 3).

Binds a ZeroMQ REP socket, answers hello / step / goodbye with a prescribed motion
(constant velocity, optionally a constant angular rate), asks for a few points (or for
--n-points random ones inside the hello's domain), and checks every request: header
fields, array names, shapes and byte lengths. Any violation is an error (exit 1).

    python3 coupling/tests/mock_packice.py --endpoint tcp://127.0.0.1:5555 \
        --velocity 0.2 --points "0.1 0.1 0.5; 0.5 0.5 0.4" --record run.jsonl

Modes for failure tests: --refuse REASON answers the hello with refuse; --die-after K
exits (without answering) when step K arrives; --stop-after K answers step K with stop
(--stop-ok / --stop-fail).

--record FILE writes one JSON line per request (header plus arrays as lists, NaN as
null) for comparing runs. Exit status 0 after a goodbye or a stop that it sent.
"""

import argparse
import json
import math
import sys
import time

import numpy as np
import zmq

FRAME = "x-forward y-port z-up; origin AP, centreline, calm waterline"
PROTOCOL = 3


class Violation(Exception):
    pass


def check(cond, what):
    if not cond:
        raise Violation(what)


def vec3(h, key):
    v = h.get(key)
    check(isinstance(v, list) and len(v) == 3 and all(isinstance(x, (int, float)) for x in v),
          f"{key} is not a list of 3 numbers: {v!r}")
    return np.array(v, dtype=float)


def decode(frames):
    check(len(frames) >= 1, "empty message")
    try:
        h = json.loads(frames[0].decode("utf-8"))
    except Exception as e:  # noqa: BLE001
        raise Violation(f"header is not JSON: {e}") from e
    check(isinstance(h, dict), "header is not an object")
    check(h.get("protocol") == PROTOCOL, f"protocol {h.get('protocol')!r}, expected {PROTOCOL}")
    arrays = {}
    entries = h.get("arrays", [])
    check(len(frames) == 1 + len(entries),
          f"{len(entries)} arrays listed, {len(frames) - 1} array frames")
    for e, f in zip(entries, frames[1:]):
        shape = tuple(e["shape"])
        check(len(f) == 8 * int(np.prod(shape)),
              f"array {e['name']}: {len(f)} bytes for shape {shape}")
        arrays[e["name"]] = np.frombuffer(f, dtype="<f8").reshape(shape)
    return h, arrays


def encode(header, arrays=()):
    header = dict(header)
    header["protocol"] = PROTOCOL
    if arrays:
        header["arrays"] = [{"name": n, "shape": list(a.shape)} for n, a in arrays]
    frames = [json.dumps(header).encode("utf-8")]
    frames += [np.ascontiguousarray(a, dtype="<f8").tobytes() for _, a in arrays]
    return frames


def jsonable(x):
    if isinstance(x, np.ndarray):
        return [jsonable(v) for v in x.tolist()]
    if isinstance(x, list):
        return [jsonable(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def parse_points(text):
    pts = []
    for chunk in text.split(";"):
        chunk = chunk.strip()
        if chunk:
            xyz = [float(v) for v in chunk.replace(",", " ").split()]
            check(len(xyz) == 3, f"point {chunk!r} has not 3 coordinates")
            pts.append(xyz)
    return np.array(pts, dtype=float).reshape(-1, 3)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--endpoint", default="tcp://127.0.0.1:5555")
    ap.add_argument("--timeout", type=float, default=120.0, help="s to wait for each request")
    ap.add_argument("--velocity", type=float, default=0.2, help="prescribed velocity along x (m/s)")
    ap.add_argument("--yaw-rate", type=float, default=0.0, help="prescribed yaw rate (rad/s)")
    ap.add_argument("--pitch-rate", type=float, default=0.0, help="prescribed pitch rate (rad/s)")
    ap.add_argument("--centre0", default="0.5 0.5 0.4", help="rotation centre at rest")
    ap.add_argument("--points", default="0.05 0.1 0.5; 0.1 1.0 0.3; 0.3 0.5 0.5; 0.5 0.5 0.4; 2 2 2",
                    help="points asked for, 'x y z; x y z; ...'")
    ap.add_argument("--n-points", type=int, default=0,
                    help="ask for this many random points in the hello's domain instead")
    ap.add_argument("--points-z", type=float, default=0.5, help="z of the random points")
    ap.add_argument("--jitter", type=float, default=0.0,
                    help="move the random points by up to this much (m) each step")
    ap.add_argument("--surface", default="0.45 0.65 21", help="z_min z_max n")
    ap.add_argument("--refuse", default=None, help="refuse the hello with this reason")
    ap.add_argument("--die-after", type=int, default=0, help="exit without reply at step K")
    ap.add_argument("--stop-after", type=int, default=0, help="answer step K with stop")
    ap.add_argument("--stop-fail", action="store_true", help="the stop has ok false")
    ap.add_argument("--expect-ranks", type=int, default=0)
    ap.add_argument("--expect-symmetry", default=None)
    ap.add_argument("--record", default=None, help="JSON lines of the requests")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()

    ctx = zmq.Context()
    sock = ctx.socket(zmq.REP)
    sock.setsockopt(zmq.LINGER, 0)
    sock.setsockopt(zmq.RCVTIMEO, int(args.timeout * 1000))
    sock.bind(args.endpoint)
    rec = open(args.record, "w") if args.record else None
    rng = np.random.default_rng(args.seed)

    vel = np.array([args.velocity, 0.0, 0.0])
    rates = np.array([0.0, args.pitch_rate, args.yaw_rate])
    centre0 = np.array([float(v) for v in args.centre0.split()])
    zmin, zmax, nz = args.surface.split()
    surface = {"z_min": float(zmin), "z_max": float(zmax), "n": int(nz)}

    def rotation(a):
        r, p, y = a
        Rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
        Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
        Rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
        return Rz @ Ry @ Rx

    def pose(t):
        # where the prescribed motion puts the zone at t: x = c + R (x0 - centre0)
        return centre0 + vel * t, rotation(rates * t)

    centroid_rest = None

    def motion(t):
        # advancing consistently: the pose at t of the prescribed motion, extrapolated
        return {"time_ref": t, "centre0": centre0.tolist(),
                "centre": (centre0 + vel * t).tolist(), "angles": (rates * t).tolist(),
                "velocity": vel.tolist(), "angular_rates": rates.tolist()}

    def log(msg):
        print(f"mock_packice: {msg}", flush=True)

    def recv():
        try:
            return sock.recv_multipart()
        except zmq.Again:
            log(f"no message from OpenFOAM within {args.timeout} s")
            sys.exit(3)

    points = None
    last_index = None
    last_time = None
    n_steps = 0
    t_start = None
    try:
        h, _ = decode(recv())
        check(h.get("type") == "hello", f"first message is {h.get('type')!r}, not hello")
        for k in ("units", "frame", "solver", "openfoam", "ranks", "patches", "symmetry", "time"):
            check(k in h, f"hello without {k}")
        check(h["units"] == "SI", "units")
        check(h["frame"] == FRAME, f"frame {h['frame']!r}")
        check(h["symmetry"] in ("none", "y0"), f"symmetry {h['symmetry']!r}")
        check(isinstance(h["patches"], list) and h["patches"], "patches")
        dmin, dmax = vec3(h, "domain_min"), vec3(h, "domain_max")
        zmin_, zmax_ = vec3(h, "zone_min"), vec3(h, "zone_max")
        check(np.all(dmin < dmax) and np.all(zmin_ < zmax_), "bounding boxes")
        if args.expect_ranks:
            check(h["ranks"] == args.expect_ranks, f"ranks {h['ranks']}, expected {args.expect_ranks}")
        if args.expect_symmetry:
            check(h["symmetry"] == args.expect_symmetry, f"symmetry {h['symmetry']}")
        log(f"hello: {json.dumps(h)}")
        if rec:
            rec.write(json.dumps(h) + "\n")
        if args.refuse:
            sock.send_multipart(encode({"type": "refuse", "reason": args.refuse}))
            log("refused")
            time.sleep(0.2)
            return 0

        if args.n_points:
            lo = dmin + 0.02 * (dmax - dmin)
            hi = dmax - 0.02 * (dmax - dmin)
            base = rng.uniform(lo, hi, size=(args.n_points, 3))
            base[:, 2] = args.points_z
            points = base
        else:
            points = parse_points(args.points)
        t0 = float(h["time"])
        check(h.get("index") == 0, f"a fresh start's hello has index {h.get('index')!r}, not 0")
        sock.send_multipart(encode(
            {"type": "welcome", "units": "SI", "frame": FRAME, "scene": "mock",
             "surface": surface, "motion": motion(t0)},
            [("points", points)]))
        last_time = t0

        while True:
            frames = recv()
            h, arrays = decode(frames)
            typ = h.get("type")
            if typ == "goodbye":
                check(isinstance(h.get("time"), (int, float)), "goodbye without time")
                log(f"goodbye at t = {h['time']} ({h.get('reason')}), {n_steps} steps")
                if rec:
                    rec.write(json.dumps(h) + "\n")
                sock.send_multipart(encode({"type": "goodbye"}))
                break
            check(typ == "step", f"message of type {typ!r}")
            n_steps += 1
            if t_start is None:
                t_start = time.time()
            idx, t, dt = h["index"], h["time"], h["dt"]
            if last_index is not None:
                check(idx == last_index + 1, f"index {idx} after {last_index}")
            check(t > last_time and abs((t - last_time) - dt) < 1e-9 * max(1.0, abs(t)),
                  f"time {t} dt {dt} after time {last_time}")
            for k in ("force_pressure", "force_viscous", "moment_pressure", "moment_viscous"):
                vec3(h, k)
            check(isinstance(h.get("written", False), bool), f"written is {h.get('written')!r}")
            if "hull_centroid" in h:
                # optional: the patches' centroid must move with the commanded pose
                cen = vec3(h, "hull_centroid")
                c, R = pose(t)
                if centroid_rest is None:
                    centroid_rest = centre0 + R.T @ (cen - c)
                else:
                    err = np.linalg.norm(c + R @ (centroid_rest - centre0) - cen)
                    check(err < 1e-9 * max(1.0, np.linalg.norm(cen)),
                          f"hull_centroid {cen} is {err:.3g} m from the commanded pose")
            names = [e["name"] for e in h.get("arrays", [])]
            check(names == ["velocity", "surface_z", "alpha"], f"arrays {names}")
            n = len(points)
            check(arrays["velocity"].shape == (n, 3), f"velocity shape {arrays['velocity'].shape}, n {n}")
            check(arrays["surface_z"].shape == (n,), f"surface_z shape {arrays['surface_z'].shape}")
            check(arrays["alpha"].shape == (n,), f"alpha shape {arrays['alpha'].shape}")
            u, zs, al = arrays["velocity"], arrays["surface_z"], arrays["alpha"]
            bad = np.isnan(u).any(axis=1)
            # alpha.water at the point: NaN exactly where the velocity is, in [0, 1] (to
            # the interpolation's round-off) elsewhere
            check(np.all(np.isnan(al[bad])), "alpha at a point with no velocity")
            good_al = al[~bad & ~np.isnan(al)]
            check(np.all((good_al >= -1e-6) & (good_al <= 1 + 1e-6)), "alpha outside [0, 1]")
            check(np.array_equal(bad, np.isnan(u).all(axis=1)), "a velocity partly NaN")
            ok = ~bad & ~np.isnan(zs)
            check(np.all((zs[ok] >= surface["z_min"] - 1e-12) & (zs[ok] <= surface["z_max"] + 1e-12)),
                  "surface_z outside [z_min, z_max]")
            if rec:
                r = dict(h)
                r["velocity"] = jsonable(u)
                r["surface_z"] = jsonable(zs)
                r["alpha"] = jsonable(al)
                r["points"] = jsonable(points)
                rec.write(json.dumps(r) + "\n")
                rec.flush()
            if n <= 10:
                log(f"step {idx} t = {t:.6g}: Fp {h['force_pressure']} Fv {h['force_viscous']}"
                    f"\n    velocity {jsonable(u)}\n    surface_z {jsonable(zs)}")
            else:
                log(f"step {idx} t = {t:.6g}: Fp {h['force_pressure']}, {n} points,"
                    f" {int(np.sum(~bad))} sampled")
            last_index, last_time = idx, t

            if args.die_after and n_steps >= args.die_after:
                log(f"dying at step {idx} without an answer")
                sock.close(0)
                ctx.term()
                return 0
            if args.stop_after and n_steps >= args.stop_after:
                okflag = not args.stop_fail
                reason = "mock: the scene's end time is reached" if okflag else "mock: the ship left the ice"
                sock.send_multipart(encode({"type": "stop", "ok": okflag, "reason": reason}))
                log(f"stop (ok {okflag}) at step {idx}")
                time.sleep(0.2)
                break
            if args.jitter and args.n_points:
                points = points + rng.uniform(-args.jitter, args.jitter, size=points.shape) * [1, 1, 0]
            sock.send_multipart(encode({"type": "motion", "index": idx, "motion": motion(t)},
                                       [("points", points)]))
    except Violation as e:
        log(f"PROTOCOL VIOLATION: {e}")
        return 1
    finally:
        if rec:
            rec.close()
    if t_start is not None and n_steps > 1:
        log(f"{n_steps} steps, {(time.time() - t_start) / max(n_steps - 1, 1):.3f} s per step")
    return 0


if __name__ == "__main__":
    sys.exit(main())
