# Tests of the engine's seam between the physics modules: a run builds the
# tasks, particles and memory of the physics its scene needs, and no other.
sph_add_physics_test(test_physics_modules)
