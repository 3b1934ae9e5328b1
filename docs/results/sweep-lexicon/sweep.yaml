# Policies for the lexicon's 20 most frequent signs on signbot's body (ASL-LEX's
# SignFrequency(M); YES and MOTHER are the paper's hand-written signs, whose policies are
# shipped already, so 18 runs). BATHROOM and CAR share the 20th rating, 6.556, with EVENING
# and LOVE; the lexicon's order (alphabetical within a rating) keeps the first two.
#   signbot sweep config/sweep-lexicon.yaml --local    # here, one run after another
#   signbot sweep collect sweeps/lexicon               # table.md, table.json
# Each run's folder (policy.onnx, policy.yaml, training.csv, training.png) is what ships in
# policies/<sign>/; a lexicon sign's file is the binary's, so no copy of it goes there.
name: lexicon
signs: [water, i_love_you, you, eat_1, oh_i_see, want_2, deaf_1, me, work, eat_2, book,
        sleep, teach_2, money_2, thank_you, parents, bathroom, car]
bodies: [signbot]
seeds: [0]
timesteps: 2000000  # the shipped policies' budget (config/signbot.yaml's train.total_timesteps)
slurm:
  time: "00:20:00"   # 500k samples took 45 s on 2 cores here
  mem: 2G
