# The paper's table (its Table 3) as a sweep: the five signs × 3 seeds × 2M samples on
# signbot's body, each run one Slurm array task of 2 cores (train.n_envs workers).
#   signbot sweep config/sweep-paper.yaml            # plan into sweeps/paper/, write the batch script
#   signbot sweep submit sweeps/paper                # sbatch
#   signbot sweep status sweeps/paper                # squeue / sacct, and each run's folder
#   signbot sweep collect sweeps/paper               # table.md, table.json
name: paper
signs: [above, snow, father, mother, yes]
bodies: [signbot]
seeds: 3
timesteps: 2000000
slurm:
  time: "00:40:00"   # 2M samples took 583 s on 2 cores here (README, Speed)
  mem: 2G
