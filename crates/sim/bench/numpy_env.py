"""A numpy batched reference of the battlefield: the speed yardstick of `scripts/bench-numpy.sh`.

B environments advance together with whole-array operations, the way a numpy user would
write this game from docs/model.md sections 1-6: eq. 2 for every UAV, the three evader manoeuvres,
captures and exits, the six reward terms, the egocentric observation (docs/model.md §5), auto-reset
with the Apollonius allocation (docs/model.md §3, solved by enumerating the feasible assignments, so
small teams only) and re-allocation after a capture. It is not part of the package and
nothing imports it; it exists so that "N times faster than numpy" is measured against the
same work, and `check` makes sure it is the same game:

    python numpy_env.py check CONFIG TRAJECTORIES   # replay `pursuit eval --trajectories`
    python numpy_env.py bench CONFIG [--envs B] [--steps S] [--seed K]
    python numpy_env.py variant CONFIG              # print CONFIG with the checks' variant

`check` replays every step of a trajectory file and requires eq. 2 (from the recorded
applied accelerations), the curve and intelligent evaders' requests, every pursuer's reward,
the captures, the exits, the reset allocation (advantage matrix and targets) and each
re-allocation to agree with the Rust environment within 1e-9 (1e-7 relative for the
advantages). `bench` prints one JSON line with env-steps/s under fixed random actions, like
`pursuit bench env`.
"""

import itertools
import json
import sys
import time
import tomllib

import numpy as np

PI = np.pi
TAU = 2.0 * np.pi
MIN_DENOMINATOR = 1e-9
NEIGHBOURS = 3
STRATEGIES = ("straight", "curve", "intelligent")


# The variant the replay checks add to the presets: the other allocation rule, the paper's
# reward readings and a wide danger ramp (lines of a preset file, replaced as text).
VARIANT = {
    'rule = "rotation-invariant"': 'rule = "paper-eq4"',
    'capture_credit = "sub-team"': 'capture_credit = "captor"',
    'exit_penalty_scope = "team"': 'exit_penalty_scope = "own"',
    "danger_distance = 5.0": "danger_distance = 20.0",
    "safe_distance = 15.0": "safe_distance = 40.0",
}


def variant(text):
    """A preset's TOML text with every `VARIANT` replacement made (each must apply)."""
    for old, new in VARIANT.items():
        if old not in text:
            raise SystemExit(f"variant: `{old}` is not in the preset")
        text = text.replace(old, new)
    return text


def wrap(a):
    """Angles wrapped to (-pi, pi]."""
    return a - TAU * np.ceil((a - PI) / TAU)


class Scenario:
    """The numbers of a preset TOML file that the game needs."""

    def __init__(self, path):
        with open(path, "rb") as f:
            c = tomllib.load(f)
        self.width, self.height = c["field"]["width"], c["field"]["height"]
        self.dt, self.max_steps = c["episode"]["dt"], c["episode"]["max_steps"]
        self.n, self.m = c["pursuers"]["count"], c["evaders"]["count"]
        self.sides = {k: c[k] for k in ("pursuers", "evaders")}
        s = c["sensing"]
        self.capture, self.detection = s["capture_radius"], s["detection_radius"]
        self.comm, self.team_radius = s["comm_range"], s["team_radius"]
        e = c["evader_strategy"]
        self.kind, self.mix = e["kind"], np.array(e["mix_weights"], float)
        self.curve_k, self.curve_m = e["curve_k"], e["curve_m"]
        self.rule = c["allocation"]["rule"]
        self.realloc = c["allocation"]["reallocate_after_capture"]
        self.r = c["reward"]
        self.encoding = c["observation"]["encoding"]
        self.top_speed = max(self.sides["pursuers"]["speed_range"][1], self.sides["evaders"]["speed_range"][1])


def limits(side):
    return np.array(side["speed_range"]), np.array(side["a_v_range"]), np.array(side["a_alpha_range"])


def eq2(x, y, v, h, a_v, a_alpha, side, dt):
    """eq. 2 with the side's limits; returns the new state (heading wrapped) and the
    accelerations applied."""
    speed, av, aa = limits(side)
    a_v = np.clip(a_v, av[0], av[1])
    a_alpha = np.clip(a_alpha, aa[0], aa[1])
    v = np.clip(v + a_v * dt, speed[0], speed[1])
    h = h + a_alpha * dt
    x = x + v * np.cos(h) * dt
    y = y + v * np.sin(h) * dt
    return x, y, v, wrap(h), a_v, a_alpha


def advantage(sc, px, py, pv, ex, ey, ev):
    """X_ij (..., n, m) of eq. 4 or its rotation-invariant variant (docs/model.md §8)."""
    px, py, pv = px[..., :, None], py[..., :, None], pv[..., :, None]
    ex, ey, ev = ex[..., None, :], ey[..., None, :], ev[..., None, :]
    k = ev / np.maximum(pv, MIN_DENOMINATOR)
    denom = 1.0 - k * k
    small = np.abs(denom) < MIN_DENOMINATOR
    denom = np.where(small, np.where(denom < 0.0, -MIN_DENOMINATOR, MIN_DENOMINATOR), denom)
    cx, cy = (ex - k * k * px) / denom, (ey - k * k * py) / denom
    radius = k * np.hypot(ex - px, ey - py) / np.abs(denom)
    if sc.rule == "paper-eq4":
        return cx - radius
    return -(np.hypot(cx - px, cy - py) + radius)


class Assignments:
    """Every map of n pursuers onto m evaders, for an exact search over the feasible ones
    (each pursuer one evader, every evader in the game at least one pursuer)."""

    def __init__(self, n, m):
        if m**n > 4096:
            raise SystemExit(f"numpy_env enumerates assignments: {n}v{m} has {m**n}, too many")
        self.targets = np.array(list(itertools.product(range(m), repeat=n)), dtype=np.int64)
        self.uses = np.zeros((len(self.targets), m), bool)
        for j in range(m):
            self.uses[:, j] = (self.targets == j).any(axis=1)

    def best(self, adv, active):
        """adv (B, n, m), active (B, m) -> targets (B, n) maximising sum X (eqs. 7-8)."""
        n = adv.shape[1]
        score = adv[:, np.arange(n)[None, :], self.targets].sum(axis=2)
        feasible = (self.uses[None, :, :] == active[:, None, :]).all(axis=2)
        return self.targets[np.argmax(np.where(feasible, score, -np.inf), axis=1)]


def team_flags(target, m):
    counts = np.stack([(target == j).sum(axis=-1) for j in range(m)], axis=-1)
    return np.take_along_axis(counts, target, axis=-1) >= 2


def evader_requests(sc, rng, strategy, ex, ey, ev, eh, start_x, start_y, base, px, py):
    """(a_v, a_alpha) requested by every evader (docs/model.md §4, eqs. 9-19), shape (B, m), and
    where that request is not a random draw (curving, or fleeing detected pursuers)."""
    _, av, _ = limits(sc.sides["evaders"])
    dt = sc.dt
    straight_av = rng.uniform(av[0], av[1], size=ex.shape) if av[1] > av[0] else np.full(ex.shape, av[0])
    # Curve: a sinusoid about the start heading, one step ahead.
    s = (ex - start_x) * np.cos(base) + (ey - start_y) * np.sin(base)
    slope = np.cos((s + ev * dt - sc.curve_m) / sc.curve_k)
    curve_aa = wrap(base + np.arctan(slope) - eh) / dt
    # Intelligent: perpendicular to the line from the detected pursuers' centroid.
    dx, dy = px[:, None, :] - ex[:, :, None], py[:, None, :] - ey[:, :, None]
    seen = dx * dx + dy * dy <= sc.detection**2
    count = seen.sum(axis=2)
    safe = np.maximum(count, 1)
    cx = (px[:, None, :] * seen).sum(axis=2) / safe
    cy = (py[:, None, :] * seen).sum(axis=2) / safe
    flee = np.arctan2(ey - cy, ex - cx) + PI / 2
    smart_aa = wrap(flee - eh) / dt
    fleeing = (strategy == 2) & (count > 0)
    a_v = np.where(strategy == 1, 0.0, np.where(fleeing, max(av[1], 0.0), straight_av))
    a_alpha = np.where(strategy == 1, curve_aa, np.where(fleeing, smart_aa, 0.0))
    return a_v, a_alpha, (strategy == 1) | fleeing


def rewards(sc, before, after, target, active, captured, out_p, out_e, formed):
    """r_i (eqs. 31-39) of every pursuer, shape (B, n); `before`/`after` are the pursuers'
    and evaders' (x, y) and the pursuers' new heading; `formed` is updated in place."""
    r = sc.r
    (bpx, bpy, bex, bey), (px, py, ph, ex, ey) = before, after
    take = lambda a: np.take_along_axis(a, target, axis=1)  # noqa: E731
    live = take(active)
    dis = np.hypot(take(bex) - bpx, take(bey) - bpy)
    tdx, tdy = take(ex) - px, take(ey) - py
    dis_next = np.hypot(tdx, tdy)
    distance = r["distance_weight"] * (dis - dis_next)
    safe = np.where(dis_next == 0.0, 1.0, dis_next)
    alignment = np.where(dis_next == 0.0, 0.0, r["alignment_weight"] * (np.cos(ph) * tdx + np.sin(ph) * tdy) / safe)
    credited = dis_next * dis_next <= sc.capture**2 if r["capture_credit"] == "captor" else True
    capture = np.where(take(captured) & credited, r["capture_bonus"], 0.0)
    total = np.where(live, distance + alignment + capture, 0.0)
    if r["exit_penalty_scope"] == "team":
        total -= (r["exit_penalty"] * out_p.sum(axis=1) + r["evader_exit_penalty"] * out_e.sum(axis=1))[:, None]
    else:
        total -= r["exit_penalty"] * out_p + r["evader_exit_penalty"] * take(out_e)
    d2 = (px[:, :, None] - px[:, None, :]) ** 2 + (py[:, :, None] - py[:, None, :]) ** 2
    n = px.shape[1]
    d2[:, np.arange(n), np.arange(n)] = np.inf
    nearest = np.sqrt(d2.min(axis=2))
    lo, hi, pen = r["danger_distance"], r["safe_distance"], r["danger_penalty"]
    ramp = -pen * (hi - nearest) / max(hi - lo, 1e-300)
    total += np.where(nearest <= lo, -pen, np.where(nearest < hi, ramp, 0.0))
    for j in range(active.shape[1]):
        members = target == j
        close = (px - ex[:, j : j + 1]) ** 2 + (py - ey[:, j : j + 1]) ** 2 <= sc.team_radius**2
        forms = ~formed[:, j] & active[:, j] & (members.sum(axis=1) >= 2) & (close | ~members).all(axis=1)
        formed[:, j] |= forms
        total += np.where(forms[:, None] & members, r["team_bonus"], 0.0)
    return total


def outside(sc, x, y):
    return (x < 0.0) | (x > sc.width) | (y < 0.0) | (y > sc.height)


class BatchedEnv:
    """B environments of one scenario, stepped together (the `bench` workload)."""

    def __init__(self, sc, envs, seed):
        self.sc, self.B, (n, m) = sc, envs, (sc.n, sc.m)
        self.rng = np.random.default_rng(seed)
        self.assign = Assignments(n, m)
        z = lambda *shape: np.zeros((envs, *shape))  # noqa: E731
        self.px, self.py, self.pv, self.ph = z(n), z(n), z(n), z(n)
        self.ex, self.ey, self.ev, self.eh = z(m), z(m), z(m), z(m)
        self.sx, self.sy, self.base = z(m), z(m), z(m)
        self.strategy = np.zeros((envs, m), np.int64)
        self.active = np.ones((envs, m), bool)
        self.formed = np.zeros((envs, m), bool)
        self.target = np.zeros((envs, n), np.int64)
        self.t = np.zeros(envs, np.int64)
        self.reset(np.ones(envs, bool))
        self.obs = self.observe()

    def spawn(self, side, rows, k):
        sc, rng = self.sc, self.rng
        margin = side["spawn_margin"]
        x = rng.uniform(margin, sc.width - margin, (rows, k))
        y = rng.uniform(margin, sc.height - margin, (rows, k))
        spread = np.radians(side["heading_spread_deg"])
        if spread >= PI:
            h = rng.uniform(-PI, PI, (rows, k))
        else:
            h = np.arctan2(sc.height / 2 - y, sc.width / 2 - x) + rng.uniform(-spread, spread, (rows, k))
        lo, hi = side["speed_range"]
        return x, y, rng.uniform(lo, hi, (rows, k)), h

    def reset(self, ended):
        sc, rows = self.sc, int(ended.sum())
        if rows == 0:
            return
        px, py, pv, ph = self.spawn(sc.sides["pursuers"], rows, sc.n)
        ex, ey, ev, eh = self.spawn(sc.sides["evaders"], rows, sc.m)
        for a, v in ((self.px, px), (self.py, py), (self.pv, pv), (self.ph, ph), (self.ex, ex), (self.ey, ey), (self.ev, ev), (self.eh, eh), (self.sx, ex), (self.sy, ey), (self.base, eh)):
            a[ended] = v
        if sc.kind == "mix":
            self.strategy[ended] = self.rng.choice(3, size=(rows, sc.m), p=sc.mix / sc.mix.sum())
        else:
            self.strategy[ended] = STRATEGIES.index(sc.kind)
        self.active[ended] = True
        self.formed[ended] = False
        self.t[ended] = 0
        adv = advantage(sc, px, py, pv, ex, ey, ev)
        self.target[ended] = self.assign.best(adv, np.ones((rows, sc.m), bool))

    def step(self, actions):
        """actions (B, n, 2) in [-1, 1]; advances every env, auto-resets the ended ones."""
        sc = self.sc
        _, av, aa = limits(sc.sides["pursuers"])
        u = np.clip(actions, -1.0, 1.0)
        req_v = av[0] + (u[..., 0] + 1.0) * 0.5 * (av[1] - av[0])
        req_a = aa[0] + (u[..., 1] + 1.0) * 0.5 * (aa[1] - aa[0])
        ev_v, ev_a, _ = evader_requests(sc, self.rng, self.strategy, self.ex, self.ey, self.ev, self.eh, self.sx, self.sy, self.base, self.px, self.py)
        before = (self.px, self.py, self.ex, self.ey)
        self.px, self.py, self.pv, self.ph, _, _ = eq2(self.px, self.py, self.pv, self.ph, req_v, req_a, sc.sides["pursuers"], sc.dt)
        ex, ey, ev, eh, _, _ = eq2(self.ex, self.ey, self.ev, self.eh, ev_v, ev_a, sc.sides["evaders"], sc.dt)
        live = self.active
        self.ex, self.ey = np.where(live, ex, self.ex), np.where(live, ey, self.ey)
        self.ev, self.eh = np.where(live, ev, self.ev), np.where(live, eh, self.eh)
        self.t += 1
        d2 = (self.px[:, :, None] - self.ex[:, None, :]) ** 2 + (self.py[:, :, None] - self.ey[:, None, :]) ** 2
        captured = live & (d2 <= sc.capture**2).any(axis=1)
        out_p = outside(sc, self.px, self.py)
        out_e = live & ~captured & outside(sc, self.ex, self.ey)
        after = (self.px, self.py, self.ph, self.ex, self.ey)
        self.reward = rewards(sc, before, after, self.target, live, captured, out_p, out_e, self.formed)
        self.active = live & ~captured
        failed = out_p.any(axis=1) | out_e.any(axis=1)
        again = sc.realloc & captured.any(axis=1) & ~failed & self.active.any(axis=1)
        if again.any():
            adv = advantage(sc, self.px[again], self.py[again], self.pv[again], self.ex[again], self.ey[again], self.ev[again])
            self.target[again] = self.assign.best(adv, self.active[again])
        ended = failed | ~self.active.any(axis=1) | (self.t >= sc.max_steps)
        self.final_obs = self.observe(ended)
        self.reset(ended)
        self.obs = self.observe()
        return self.obs, self.reward, ended

    def observe(self, rows=slice(None)):
        """The egocentric observation (docs/model.md §5) of every pursuer of envs `rows`."""
        st = [a[rows] for a in (self.px, self.py, self.pv, self.ph, self.ex, self.ey, self.ev, self.eh, self.active, self.target)]
        return observation(self.sc, *st)


def observation(sc, px, py, pv, ph, ex, ey, ev, eh, active, target):
    """(B, n, 8 + 6 (3 + m)) egocentric observations (docs/model.md §5) from the state arrays."""
    n, m, rows = sc.n, sc.m, px.shape[0]
    inv_l, inv_v = 1.0 / max(sc.width, sc.height), 1.0 / sc.top_speed
    o = np.zeros((rows, n, 8 + 6 * (NEIGHBOURS + m)), np.float32)
    c, s = np.cos(ph), np.sin(ph)
    o[..., 0], o[..., 1], o[..., 2] = c, s, pv * inv_v
    o[..., 3] = team_flags(target, m)
    o[..., 4], o[..., 5] = px * inv_l, (sc.width - px) * inv_l
    o[..., 6], o[..., 7] = py * inv_l, (sc.height - py) * inv_l
    cc, ss = c[..., None], s[..., None]

    def relative(out, ox, oy, ov, oh, present):
        # Another UAV in the pursuer's frame: rotate world vectors by -heading.
        dx, dy = ox - px[..., None], oy - py[..., None]
        r = np.hypot(dx, dy)
        safe = np.where(r > 0, r, 1.0)
        vx, vy = ov * np.cos(oh), ov * np.sin(oh)
        out[..., 0] = present
        out[..., 1] = r * inv_l * present
        out[..., 2] = np.where(r > 0, (cc * dx + ss * dy) / safe, 1.0) * present
        out[..., 3] = np.where(r > 0, (-ss * dx + cc * dy) / safe, 0.0) * present
        out[..., 4] = (cc * vx + ss * vy) * inv_v * present
        out[..., 5] = (-ss * vx + cc * vy) * inv_v * present

    d2 = (px[:, :, None] - px[:, None, :]) ** 2 + (py[:, :, None] - py[:, None, :]) ** 2
    d2[:, np.arange(n), np.arange(n)] = np.inf
    d2 = np.where(d2 <= sc.comm**2, d2, np.inf)
    k = min(NEIGHBOURS, n - 1)
    idx = np.argsort(d2, axis=2, kind="stable")[:, :, :k]
    present = np.take_along_axis(d2, idx, axis=2) < np.inf
    b = np.arange(rows)[:, None, None]
    block = o[..., 8 : 8 + 6 * k].reshape(rows, n, k, 6)
    relative(block, px[b, idx], py[b, idx], pv[b, idx], ph[b, idx], present)
    o[..., 8 : 8 + 6 * k] = block.reshape(rows, n, 6 * k)
    # Own evader first, then the others in index order.
    j = np.arange(m)[None, None, :]
    order = np.argsort(np.where(j == target[..., None], -1, j), axis=2)
    block = o[..., 8 + 6 * NEIGHBOURS :].reshape(rows, n, m, 6)
    relative(block, ex[b, order], ey[b, order], ev[b, order], eh[b, order], active[b, order])
    o[..., 8 + 6 * NEIGHBOURS :] = block.reshape(rows, n, 6 * m)
    return o


def check(config, path):
    """Replays a trajectory file and compares every recorded step with this module's game."""
    sc = Scenario(config)
    assign = Assignments(sc.n, sc.m)
    pid = [f"p{i}" for i in range(sc.n)]
    eid = [f"e{j}" for j in range(sc.m)]
    worst = {"eq2": 0.0, "requests": 0.0, "rewards": 0.0, "advantage": 0.0}
    counts = {"episodes": 0, "steps": 0, "reallocations": 0}

    def states(step):
        a = {x["id"]: x for x in step["agents"]}
        get = lambda ids, k: np.array([[a[i].get(k, 0.0) for i in ids]])  # noqa: E731
        return {k: (get(pid, k), get(eid, k)) for k in ("x", "y", "v", "heading", "a_v", "a_alpha", "active")}

    def close(what, got, want, tol=1e-9, rel=False):
        err = np.max(np.abs(np.asarray(got, float) - np.asarray(want, float)) / (np.abs(want) if rel else 1.0), initial=0.0)
        worst[what] = max(worst[what], float(err))
        if not err <= tol:
            raise SystemExit(f"episode {counts['episodes']}, step {counts['steps']}: {what} differs by {err}: {got} vs {want}")

    header, prev, target, formed, plan = None, None, None, None, None
    for line in open(path):
        row = json.loads(line)
        if row["kind"] == "header":
            header, prev = row, None
            target = np.array([[eid.index(p["target"]) for p in row["pursuers"]]])
            strategy = np.array([[STRATEGIES.index(e["strategy"]) for e in row["evaders"]]])
            formed = np.zeros((1, sc.m), bool)
        elif row["kind"] == "step" and prev is None:
            prev = states(row)
            xs, ys, vs = prev["x"], prev["y"], prev["v"]
            adv = advantage(sc, xs[0], ys[0], vs[0], xs[1], ys[1], vs[1])
            close("advantage", adv[0], np.array(header["advantage"]), tol=1e-7, rel=True)
            if not (assign.best(adv, np.ones((1, sc.m), bool)) == target).all():
                raise SystemExit(f"episode {counts['episodes']}: reset allocation differs")
            plan = (prev["x"][1], prev["y"][1], prev["heading"][1])
        elif row["kind"] == "step":
            now = states(row)
            counts["steps"] += 1
            for side, k in (("pursuers", 0), ("evaders", 1)):
                live = prev["active"][k].astype(bool) if k == 1 else np.ones((1, sc.n), bool)
                x, y, v, h, _, _ = eq2(prev["x"][k], prev["y"][k], prev["v"][k], prev["heading"][k], now["a_v"][k], now["a_alpha"][k], sc.sides[side], sc.dt)
                for got, key in ((x, "x"), (y, "y"), (v, "v")):
                    close("eq2", np.where(live, got, now[key][k]), now[key][k])
                close("eq2", np.where(live, wrap(h - now["heading"][k] + PI) - PI, 0.0), 0.0)
            live_e = prev["active"][1].astype(bool)
            rng = np.random.default_rng(0)
            req_v, req_a, fixed = evader_requests(sc, rng, strategy, prev["x"][1], prev["y"][1], prev["v"][1], prev["heading"][1], *plan, prev["x"][0], prev["y"][0])
            _, av, aa = limits(sc.sides["evaders"])
            det = live_e & fixed
            close("requests", np.where(det, np.clip(req_v, *av), now["a_v"][1]), now["a_v"][1])
            close("requests", np.where(det, np.clip(req_a, *aa), now["a_alpha"][1]), now["a_alpha"][1])
            drawn = live_e & ~fixed
            close("requests", np.where(drawn, now["a_alpha"][1], 0.0), 0.0)
            if not ((now["a_v"][1] >= av[0]) & (now["a_v"][1] <= av[1]) | ~drawn).all():
                raise SystemExit(f"episode {counts['episodes']}, step {counts['steps']}: a straight a_v outside {av}")
            captured = np.array([[e in row["captured"] for e in eid]])
            out = set(row["out_of_bounds"])
            out_p, out_e = np.array([[p in out for p in pid]]), np.array([[e in out for e in eid]])
            d2 = (now["x"][0][:, :, None] - now["x"][1][:, None, :]) ** 2 + (now["y"][0][:, :, None] - now["y"][1][:, None, :]) ** 2
            if not ((live_e & (d2 <= sc.capture**2).any(axis=1)) == captured).all():
                raise SystemExit(f"episode {counts['episodes']}, step {counts['steps']}: captures differ")
            want_out = np.concatenate([outside(sc, now["x"][0], now["y"][0]), live_e & ~captured & outside(sc, now["x"][1], now["y"][1])], axis=1)
            if not (want_out == np.concatenate([out_p, out_e], axis=1)).all():
                raise SystemExit(f"episode {counts['episodes']}, step {counts['steps']}: exits differ")
            before = (prev["x"][0], prev["y"][0], prev["x"][1], prev["y"][1])
            after = (now["x"][0], now["y"][0], now["heading"][0], now["x"][1], now["y"][1])
            r = rewards(sc, before, after, target, live_e, captured, out_p, out_e, formed)
            close("rewards", r[0], [row["rewards"][p] for p in pid])
            active = live_e & ~captured
            if "allocation" in row:
                counts["reallocations"] += 1
                adv = advantage(sc, now["x"][0], now["y"][0], now["v"][0], now["x"][1], now["y"][1], now["v"][1])
                target = assign.best(adv, active)
                want = [eid.index(a["target"]) for a in row["allocation"]]
                if list(target[0]) != want:
                    raise SystemExit(f"episode {counts['episodes']}, step {counts['steps']}: re-allocation {list(target[0])} vs {want}")
            prev = now
        elif row["kind"] == "end":
            counts["episodes"] += 1
    print(json.dumps({"check": "ok", **counts, "largest_differences": worst}))


def bench(config, envs, steps, seed):
    sc = Scenario(config)
    if sc.encoding != "egocentric":
        raise SystemExit("numpy_env writes the egocentric observation only")
    env = BatchedEnv(sc, envs, seed)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (envs, sc.n, 2))
    env.step(actions)
    start = time.perf_counter()
    for _ in range(steps):
        env.step(actions)
    elapsed = time.perf_counter() - start
    print(json.dumps({"framework": f"numpy {np.__version__}", "envs": envs, "steps": steps, "env_steps_per_s": envs * steps / elapsed}))


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) >= 3 and args[0] == "check":
        check(args[1], args[2])
    elif len(args) == 2 and args[0] == "variant":
        with open(args[1]) as f:
            sys.stdout.write(variant(f.read()))
    elif len(args) >= 2 and args[0] == "bench":
        opts = dict(zip(args[2::2], args[3::2]))
        bench(args[1], int(opts.get("--envs", 1024)), int(opts.get("--steps", 300)), int(opts.get("--seed", 0)))
    else:
        raise SystemExit(__doc__)
