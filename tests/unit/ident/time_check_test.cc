#include "amcgen/ident/time_check.h"

#include <gtest/gtest.h>

#include "synthetic_log.h"

namespace amcgen {
namespace {

Eigen::MatrixXd A_unstable() { return test::two_state_A(0.3); }  // x2 unstable
Eigen::MatrixXd A_stable() { return test::two_state_A(-0.5); }
Eigen::MatrixXd B_unstable() { return test::two_state_B(); }

TEST(TimeCheck, TheTrueModelPredictsItsLogExactly) {
  const IdentLog log = test::synthetic_log(A_unstable(), B_unstable(), 0.01, 3000, 3);
  const TimeCheck c = time_domain_check(A_unstable(), B_unstable(), log);
  EXPECT_DOUBLE_EQ(c.segment_s, 1.0 / 0.3);  // 1 / max Re(lambda), inside [1, 5] s
  // The same discretisation as the log's: only round-off separates them.
  for (double t : c.theil) EXPECT_LT(t, 1e-12);
  EXPECT_EQ(c.samples, 3000);
}

TEST(TimeCheck, AWrongGainShowsInTheStateItDrives) {
  const IdentLog log = test::synthetic_log(A_stable(), B_unstable(), 0.01, 3000, 3);
  Eigen::MatrixXd B = B_unstable();
  B(1, 1) *= 1.2;
  const TimeCheck c = time_domain_check(A_stable(), B, log);
  EXPECT_EQ(c.segment_s, 5.0);   // stable: the longest segment
  EXPECT_LT(c.theil[0], 1e-12);  // x1 does not hear u2
  EXPECT_GT(c.theil[1], 0.02);
  EXPECT_LT(c.theil[1], 0.1);  // a 20 % error in part of x2's input: at most 0.2 / 2.2
}

}  // namespace
}  // namespace amcgen
