#!/usr/bin/env bash
# Writes the job lists of docs/results.md's experiments: runs/main/jobs.txt (the bars:
# preset defaults, 3000 rounds) and runs/ablation/jobs.txt (1000 rounds, one change off at a
# time). Run them with experiments/run_jobs.py FILE, two at a time on two cores.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p runs/main runs/ablation
{
  for s in 1 2 3 4 5; do
    for p in paper-4v2 paper-4v2-inward; do
      echo "runs/main/$p-m3ddpg-s$s $p m3ddpg $s"
      echo "runs/main/$p-pso-m3ddpg-s$s $p pso-m3ddpg $s"
    done
  done
  for s in 1 2 3 4 5; do echo "runs/main/paper-2v2-m3ddpg-s$s paper-2v2 m3ddpg $s"; done
  # g1 takes about 10 minutes a run (600 steps of 9 UAVs); seeds 3-5 came a session later.
  for s in 1 2 3 4 5; do echo "runs/main/g1-6v3-m3ddpg-s$s unseen/g1-6v3 m3ddpg $s"; done
  for s in 1 2 3 4 5; do
    echo "runs/main/g2-3v1-m3ddpg-s$s unseen/g2-3v1 m3ddpg $s"
    echo "runs/main/g3-6v2-m3ddpg-s$s unseen/g3-6v2 m3ddpg $s"
  done
} > runs/main/jobs.txt
E="--set train.episodes=1000"
{
  for p in paper-4v2 paper-4v2-inward; do
    for s in 1 2 3; do
      echo "runs/ablation/$p-all-s$s $p m3ddpg $s $E"
      echo "runs/ablation/$p-paper_obs-s$s $p m3ddpg $s $E --set observation.encoding=paper"
      echo "runs/ablation/$p-no_realloc-s$s $p m3ddpg $s $E --set allocation.reallocate_after_capture=false"
      echo "runs/ablation/$p-separate_nets-s$s $p m3ddpg $s $E --set train.share_networks=false"
      echo "runs/ablation/$p-paper_reward_rules-s$s $p m3ddpg $s $E --set reward.capture_credit=captor --set reward.exit_penalty_scope=own"
      echo "runs/ablation/$p-no_td3-s$s $p m3ddpg $s $E --set train.twin_critic=false --set train.policy_delay=1 --set train.target_noise_std=0"
      echo "runs/ablation/$p-one_step-s$s $p m3ddpg $s $E --set train.n_step=1"
      echo "runs/ablation/$p-unscaled_reward-s$s $p m3ddpg $s $E --set train.reward_scale=1"
      echo "runs/ablation/$p-global_critic-s$s $p m3ddpg $s $E --set train.critic_input=global"
      echo "runs/ablation/$p-no_danger_ramp-s$s $p m3ddpg $s $E --set reward.safe_distance=5"
      echo "runs/ablation/$p-none-s$s $p m3ddpg $s $E --set observation.encoding=paper --set allocation.reallocate_after_capture=false --set train.share_networks=false --set reward.capture_credit=captor --set reward.exit_penalty_scope=own --set train.twin_critic=false --set train.policy_delay=1 --set train.target_noise_std=0 --set train.n_step=1 --set train.reward_scale=1 --set train.critic_input=global --set train.eval_every=0"
    done
  done
} > runs/ablation/jobs.txt
echo "runs/main/jobs.txt runs/ablation/jobs.txt"
