# The base of the preview study (jobs/speed-accuracy/run.sh --preview): case I at 0.164 m/s at
# the preview settings of cases/preview/quick.yaml (moduli / 1000, DEM step 1.25e-5 s, 8 000
# cells), with 15 s of flow instead of 30: its inversion ends at about 6 s, so 15 s still
# average the heights over some 9 s after it, and the 19 points take about three hours here.
base: [../../cases/paper/I-0.164.yaml, ../../cases/preview/quick.yaml]
time:
  end: 15.0
