#!/usr/bin/env python3
"""The default learner's update (docs/experiments.md, "The update") written in PyTorch, timed
on one thread, so that `scripts/bench-torch.sh` can set it beside `pursuit bench train`.

    torch_update.py [--pursuers 4] [--evaders 2] [--batch 128] [--updates 300] [--hidden 64,64]

Same shapes and operations as the Rust update: one actor shared by the n pursuers, twin
critics on the pursuer's own egocentric observation and the joint action rotated so that its
own action comes first, TD3 target smoothing (0.2, clip 0.5), MAAL steps of 0.01 for the
team-mates in the critic target and in the actor's objective, gradient-norm clip 0.5, Adam,
an actor step every second update, soft updates with tau 0.01. The data are random: the
time of an update does not depend on the numbers. Prints one JSON line.
"""
import argparse
import json
import time

import torch
from torch import nn


def mlp(widths):
    layers = []
    for k in range(len(widths) - 1):
        layers.append(nn.Linear(widths[k], widths[k + 1]))
        if k + 2 < len(widths):
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--pursuers", type=int, default=4)
    parser.add_argument("--evaders", type=int, default=2)
    parser.add_argument("--batch", type=int, default=128)
    parser.add_argument("--updates", type=int, default=300)
    parser.add_argument("--hidden", default="64,64")
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)

    n, b = args.pursuers, args.batch
    # The egocentric observation (docs/model.md §5): 8 own numbers, 6 per slot, 3 team-mate slots.
    obs_dim = 8 + 6 * (3 + args.evaders)
    hidden = [int(h) for h in args.hidden.split(",")]
    joint = 2 * n
    actor = mlp([obs_dim, *hidden, 2])
    critics = [mlp([obs_dim + joint, *hidden, 1]) for _ in range(2)]
    target_actor = mlp([obs_dim, *hidden, 2])
    target_actor.load_state_dict(actor.state_dict())
    target_critics = [mlp([obs_dim + joint, *hidden, 1]) for _ in range(2)]
    for t, c in zip(target_critics, critics):
        t.load_state_dict(c.state_dict())
    actor_opt = torch.optim.Adam(actor.parameters(), lr=0.005)
    critic_opts = [torch.optim.Adam(c.parameters(), lr=0.005) for c in critics]
    # alpha per rotated block: 0 for the pursuer itself, 0.01 for each team-mate.
    alpha = torch.full((1, n, 1), 0.01)
    alpha[0, 0, 0] = 0.0
    # rotation[i] = (i, i+1, .., i-1): a joint action rotated for pursuer i.
    rotation = torch.tensor([[(i + k) % n for k in range(n)] for i in range(n)])

    def batch():
        return (
            torch.rand(b, n, obs_dim) * 2 - 1,
            torch.rand(b, n, 2) * 2 - 1,
            torch.randn(b, n),
            torch.full((b,), 0.98**3),
            torch.rand(b, n, obs_dim) * 2 - 1,
        )

    def rotated(actions):
        # (b, n, 2) -> (b * n, 2n): row (r, i) holds r's actions in pursuer i's order.
        return actions[:, rotation, :].reshape(b * n, joint)

    def maal(critic, state, actions):
        # a* = a - alpha g / |g| per agent block, g = dQ/da (eq. 27), as a constant.
        a = actions.detach().requires_grad_(True)
        q = critic(torch.cat([state, a], 1))
        (g,) = torch.autograd.grad(q.sum(), a)
        g = g.view(-1, n, 2)
        norm = g.norm(dim=2, keepdim=True).clamp_min(1e-12)
        return (a.detach().view(-1, n, 2) - alpha * g / norm).view(-1, joint)

    def soft_update(target, online, tau=0.01):
        with torch.no_grad():
            for t, s in zip(target.parameters(), online.parameters()):
                t.mul_(1 - tau).add_(s, alpha=tau)

    def update(step, data):
        obs, act, reward, discount, next_obs = data
        x = obs.reshape(b * n, obs_dim)
        x_next = next_obs.reshape(b * n, obs_dim)
        with torch.no_grad():
            a_next = torch.tanh(target_actor(next_obs))
            a_next = (a_next + (0.2 * torch.randn_like(a_next)).clamp(-0.5, 0.5)).clamp(-1, 1)
        a_next_star = maal(target_critics[0], x_next, rotated(a_next))
        with torch.no_grad():
            inp = torch.cat([x_next, a_next_star], 1)
            q_next = torch.min(target_critics[0](inp), target_critics[1](inp))
            y = reward.reshape(-1, 1) + discount.repeat_interleave(n).reshape(-1, 1) * q_next
        inp = torch.cat([x, rotated(act)], 1)
        for critic, opt in zip(critics, critic_opts):
            loss = ((critic(inp) - y) ** 2).mean()
            opt.zero_grad(set_to_none=True)
            loss.backward()
            nn.utils.clip_grad_norm_(critic.parameters(), 0.5)
            opt.step()
        if step % 2 == 1:
            pre = actor(x)
            mu = torch.tanh(pre)
            with_mu = rotated(act).clone()
            with_mu[:, :2] = mu.detach()
            star = maal(critics[0], x, with_mu)
            joint_action = torch.cat([mu, star[:, 2:]], 1)
            loss = -critics[0](torch.cat([x, joint_action], 1)).mean() + 1e-3 * (pre**2).mean()
            actor_opt.zero_grad(set_to_none=True)
            loss.backward()
            nn.utils.clip_grad_norm_(actor.parameters(), 0.5)
            actor_opt.step()
            soft_update(target_actor, actor)
        for t, c in zip(target_critics, critics):
            soft_update(t, c)

    data = [batch() for _ in range(16)]
    for step in range(10):
        update(step, data[step % 16])
    start = time.perf_counter()
    for step in range(args.updates):
        update(step, data[step % 16])
    ms = (time.perf_counter() - start) * 1e3 / args.updates
    print(json.dumps({
        "framework": "pytorch " + torch.__version__,
        "agents": n,
        "batch": b,
        "threads": args.threads,
        "ms_per_update": ms,
    }))


if __name__ == "__main__":
    main()
