# SPDX-License-Identifier: Apache-2.0
# The simulator's own checks (renderer vs camera model, world geometry,
# plant) and the closed-loop short scenarios against the product pipeline.
followd_test(test_sim_world integration SOURCES test_sim_world.cpp
             LIBS followd::simworld followd::app)
followd_test(test_sim_scenarios integration SOURCES test_sim_scenarios.cpp
             LIBS followd::simworld followd::app)
followd_test(test_sim_people_detect integration SOURCES test_sim_people_detect.cpp
             LIBS followd::simworld followd::app)
