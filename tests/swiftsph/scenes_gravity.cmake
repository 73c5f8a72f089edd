# The gravity scenes (plummer, evrard, clustered-box, cold-collapse): their
# built particles against the analytic models, with bounds from the
# sampling noise (test_gravity_scenes.c says how), and bad Scene:* values
# refused naming the key.  Builds only, no engine: ~5 s on one core.
sph_add_test(test_gravity_scenes test_gravity_scenes.c physics_support.c)
set_tests_properties(test_gravity_scenes PROPERTIES LABELS physics TIMEOUT 120)
