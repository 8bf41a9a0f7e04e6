# SPDX-License-Identifier: Apache-2.0
# The tracker on the simulator's rendered people (open loop, static camera).
followd_test(test_track_sim_figures integration SOURCES test_track_sim_figures.cpp
             LIBS followd::track followd::simworld)
