# config/sweep-paper.yaml at 400k samples per run instead of 2M (what fitted in one session
# here): the paper's five signs × 3 seeds on signbot's body, each run one Slurm array task of
# 2 cores. Run on the one-node test cluster of tests/fixtures/slurm_cluster.sh:
#   signbot sweep docs/results/sweep-paper/sweep.yaml --dir /tmp/sw/paper
#   signbot sweep submit /tmp/sw/paper
#   signbot sweep collect /tmp/sw/paper --out docs/results/sweep-paper
name: paper-400k
signs: [above, snow, father, mother, yes]
bodies: [signbot]
seeds: 3
timesteps: 400000
slurm:
  time: "00:40:00"
  mem: 2G
