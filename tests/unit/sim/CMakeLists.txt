# SPDX-License-Identifier: Apache-2.0
# The simulator's metrics on scripted inputs (no rendering, no pipeline):
# each count the scenario tests assert on is shown to move.
followd_test(test_sim_metrics unit SOURCES test_sim_metrics.cpp LIBS followd::simworld)
