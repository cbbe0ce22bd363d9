# Report tests: ticks and mapping, decimation, figures (size, not blank), determinism, robustness;
# the articulated arm's joint-space figures (Table 7.1); index.html's verdict-first page.
# SPDX-License-Identifier: MIT
pfr_gtest(test_report
  SOURCES test_plot.cpp test_figures.cpp test_joint_figures.cpp test_index.cpp test_readable.cpp
          report_test_util.hpp
  LIBS pfr_report)
