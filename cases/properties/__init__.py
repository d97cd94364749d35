"""The property suite: the identities of the seeds, checked on Hypothesis-generated robots
(:mod:`cases.strategies`) for every engine, as pytest test modules.

Run it with ``pytest --pyargs cases.properties`` (all installed built-in engines) or
``pytest --pyargs cases.properties --robocheck-engine mypkg.adapter:MyEngine`` (the
plugin :mod:`cases.pytest_plugin`, installed with robocheck, provides the option, the
``robocheck_engine_spec`` fixture and the Hypothesis profiles dev / ci / thorough).

=============================  ==========================================================  =================
property                       identity (Siciliano et al. 2009 / De Luca's seed)           test module
=============================  ==========================================================  =================
B_symmetric_positive_definite  B(q) = B^T(q) > 0 (7.2)                                     test_inertia
B_independent_of_q1            B(q) does not depend on q_1 (7.2)                           test_inertia
T_half_qd_B_qd                 T = 1/2 qd^T B qd (7.32)                                    test_inertia
Bdot_minus_2C_skew             B-dot - 2C skew-symmetric, B-dot by FD of B along qd (7.49)  test_coriolis
qd_N_qd_zero                   qd^T (B-dot - 2C) qd = 0 with C qd from the bias (7.50)      test_coriolis
static_torque_JT_gamma         tau = J^T gamma_e (3.111)                                    test_statics
virtual_work                   tau^T dq = gamma_e^T [dp; dphi] from FK displacements (3.8)  test_statics
J_is_dFK_dq                    J = d FK / dq (3.1)                                          test_kinematics
tau_B_qdd_C_qd_g               tau = B qdd + C qd + F_v qd + F_s sgn(qd) + g (7.42, 7.3.1)   test_equations_of_motion
forward_inverts_inverse        FD(q, qd, ID(q, qd, qdd)) = qdd (7.5)                        test_equations_of_motion
g_is_dU_dq                     g = (dU/dq)^T (7.39)                                         test_gravity
g_linear_in_g0                 g(q; s g0) = s g(q; g0) (7.39)                               test_gravity
base_rotation_invariance       B, g, h unchanged by a rotation about g0 along z_0           test_gravity
energy_balance                 d(T + U)/dt = qd^T (tau - F(qd)) along RK4 motion (7.3.1)    test_energy
=============================  ==========================================================  =================

Tolerances: :mod:`cases.properties.tolerances`; failing examples:
:mod:`cases.properties.counterexamples`; docs/properties.md for users.
"""
