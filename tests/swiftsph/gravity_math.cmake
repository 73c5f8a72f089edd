# Tests of the fast multipole method (swiftsph/src/gravity/multipole.c,
# grav_p2p.c, gravity_tasks.c): each operator against analytic values and
# direct sums (test_multipole), and the task functions on a tree against
# direct summation, open and periodic (test_gravity_tree).
sph_add_test(test_multipole test_multipole.c)
sph_add_test(test_gravity_tree test_gravity_tree.c)
