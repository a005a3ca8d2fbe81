# The demo's bed for restart tests: a short settling stage, then 0.1 s of flow with a
# checkpoint at 0.05 s (tests/app/restart_test.sh). The alumina is held for the first 0.05 s,
# so that restarts and --from runs must carry the DEM's clock (a run that lost it would hold
# the alumina again and part from the uninterrupted one).
base: ../../cases/demo.yaml
name: restart-small
species:
  - {release_time: 0.05}
  - {}
time:
  settle: 0.2
  end: 0.1
output:
  particles_interval: 0.025
  fields_interval: 0.05
  monitor_interval: 0.005
  checkpoint_interval: 0.05
