// The check of a diagnosis by runs of its proposed model (loop/diagnose.h: run_check,
// checked_verdict): the runs' chi2 tested on n - k degrees of freedom against the chi-square
// distribution's published quantiles, and an EXPLAINED that the runs reject withdrawn.
#include <gtest/gtest.h>

#include <cmath>

#include "diagnose.h"

using namespace dibble::loop;

namespace {
const std::string kExplained = "EXPLAINED: dmt on soil-soil: surface_energy = 1.2 [0.4, 2+] J/m^2 (95 %), a missing effect. "
                               "The misfit that remains is noise (chi2/n 69 -> 1.1, p = 0.4)";
}

// The chi-square distribution's upper 5 % point for 10 degrees of freedom is 18.307 and its upper
// 1 % point 23.209 (Abramowitz & Stegun 1964, table 26.8): p there is alpha, whatever n and k
// make up n - k = 10.
TEST(DiagnoseCheck, TheRunsChi2IsTestedOnNMinusKDegreesOfFreedom) {
  EXPECT_NEAR(run_check(18.307, 11, 1, 0.05).p, 0.05, 2e-4);
  EXPECT_NEAR(run_check(18.307, 12, 2, 0.05).p, 0.05, 2e-4);
  EXPECT_NEAR(run_check(23.209, 10, 0, 0.05).p, 0.01, 1e-4);
  EXPECT_DOUBLE_EQ(run_check(18.307, 11, 1, 0.05).dof, 10.0);
  // For an even number of degrees of freedom 2m the upper tail is exp(-x/2) sum_{i<m} (x/2)^i / i!.
  for (double x : {5.0, 12.0, 18.6, 30.0}) {
    double term = 1, sum = 0;
    for (int i = 0; i < 5; ++i) sum += term, term *= 0.5 * x / (i + 1);
    EXPECT_NEAR(run_check(x, 13, 3, 0.05).p, std::exp(-0.5 * x) * sum, 1e-9) << x;
  }
  EXPECT_TRUE(run_check(18.6, 11, 1, 0.05).rejected);   // p 0.0456
  EXPECT_FALSE(run_check(18.0, 11, 1, 0.05).rejected);  // p 0.055
  EXPECT_FALSE(run_check(18.6, 11, 1, 0.01).rejected);  // the diagnosis' own alpha decides
}

TEST(DiagnoseCheck, AnExplainedTheRunsRejectIsWithdrawnAndQuoted) {
  const std::string v = checked_verdict(kExplained, run_check(18.6, 11, 1, 0.05), 0.05);
  EXPECT_EQ(v.rfind("NOT CONFIRMED: ", 0), 0u) << v;
  EXPECT_NE(v.find("p = 0.0456 on 10 degrees of freedom"), std::string::npos) << v;
  EXPECT_NE(v.find("treat it as PARTIAL"), std::string::npos) << v;
  EXPECT_NE(v.find("The prediction was: " + kExplained), std::string::npos) << v;
}

TEST(DiagnoseCheck, OtherVerdictsKeepTheirWordAndGainTheRunsNumbers) {
  const std::string agree = checked_verdict(kExplained, run_check(18.0, 11, 1, 0.05), 0.05);
  EXPECT_EQ(agree.rfind(kExplained + ". Checked by runs of the proposed model: chi2 = 18 over 11 samples", 0), 0u) << agree;
  EXPECT_NE(agree.find("the runs agree"), std::string::npos) << agree;
  const std::string partial = "PARTIAL: friction of soil-soil ... unexplained misfit remains in repose";
  const std::string p = checked_verdict(partial, run_check(40, 11, 1, 0.05), 0.05);
  EXPECT_EQ(p.rfind(partial + ". Checked by runs", 0), 0u) << p;
  EXPECT_NE(p.find("the runs, too, leave misfit beyond noise"), std::string::npos) << p;
}
