# The demo's bed for restart tests: a short settling stage, then 0.1 s of flow with a
# checkpoint at 0.05 s (tests/app/restart_test.sh).
base: ../../cases/demo.yaml
name: restart-small
time:
  settle: 0.2
  end: 0.1
output:
  particles_interval: 0.025
  fields_interval: 0.05
  monitor_interval: 0.005
  checkpoint_interval: 0.05
