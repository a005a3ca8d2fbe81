# The base of the speed-against-accuracy study at the paper's settings (jobs/speed-accuracy/
# run.sh): case I at 0.164 m/s as cases/paper/I-0.164.yaml runs it, with 15 s of flow instead of
# 30. Its inversion ends at about 6 s (t_inv 6.1 s in cases/paper/RESULTS.md), so 15 s still
# average the heights over some 9 s after it, and the 18 points take about a third of the time.
base: ../../cases/paper/I-0.164.yaml
time:
  end: 15.0
