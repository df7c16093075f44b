# Table 4.4 recipe (all defaults) on the benchmark dataset; only the thread count is set.
dataset: "@DATASET@"
model: phase1-cnn
task: "@TASK@"
threads: 1
# The seed's epochs held 26,800 clips; ours ~2,000. To keep Table 4.4's epoch-based schedule
# (ReduceLROnPlateau patience 3, early stopping patience 5) meaningful at a CPU-sized cost,
# an epoch here is 8,000 clips (about four shuffled passes): 3.4x fewer steps per epoch
# than the seed's, instead of 13x.
epoch_clips: 8000
