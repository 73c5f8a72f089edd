# Tests of the periodic box's PM mesh (gravity/pm_mesh.c): a sinusoid
# against its analytic potential and force, a point mass (mesh + short
# range) against an Ewald sum, a uniform lattice, momentum, threads and
# bad input.
sph_add_test(test_pm_mesh test_pm_mesh.c)
