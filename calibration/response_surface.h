#pragma once
// Response surfaces: least-squares polynomials in the coded factors, with the ANOVA of a
// designed experiment as Design-Expert reports it (the seed's Table 5).
//
//   y = sum_k b_k prod_i x_i^e_ki + error,  x coded in [-1, 1]
//
// ANOVA (Montgomery 2017, ch. 10-11; Myers, Montgomery & Anderson-Cook 2016):
//   SS_T = sum (y - ybar)^2, SS_E = sum (y - yhat)^2, SS_model = SS_T - SS_E (df p - 1)
//   term SS: Type III (partial), SS_E without the term minus SS_E with it (df 1)
//   F = MS / MS_E, p = P(F(df, df_E) > F) (Boost.Math's F distribution)
//   pure error: SS of replicated runs about their means (df sum (n_g - 1)); lack of fit =
//   SS_E - SS_pe (df df_E - df_pe), F_lof = MS_lof / MS_pe
//   R^2 = 1 - SS_E/SS_T; adjusted 1 - (SS_E/df_E)/(SS_T/(n-1)); predicted 1 - PRESS/SS_T with
//   PRESS = sum (e_i / (1 - h_ii))^2; CV = sqrt(MS_E)/ybar; adequate precision =
//   (max yhat - min yhat) / sqrt(p MS_E / n) (Design-Expert's signal-to-noise ratio)
//   diagnostics: leverage h_ii; externally studentised residual e_i / sqrt(s_(i)^2 (1 - h_ii)),
//   s_(i)^2 = ((n - p) MS_E - e_i^2 / (1 - h_ii)) / (n - p - 1); Cook's distance
//   e_i^2 h_ii / (p MS_E (1 - h_ii)^2). A run is flagged when |t| > 3.5 or Cook's D > 1.
#include <string>
#include <vector>

#include "design.h"

namespace dibble::calibration {

// A term: the exponent of each factor ({1, 1, 0, 0} = AB, {2, 0, 0, 0} = A^2).
using Term = std::vector<int>;
std::string term_name(const Term& t, const std::vector<std::string>& letters);  // "A^2B"; "Intercept"
// The seed's letters A, B, C... for k factors.
std::vector<std::string> letters(size_t k);

std::vector<Term> linear_terms(size_t k);
std::vector<Term> quadratic_terms(size_t k);  // intercept, linear, two-factor interactions, squares
// The seed's model (its eq. 7): full quadratic plus A2B, A2C, A2D, AB2, AC2, B2C, B2D, BC2, A2B2,
// A2C2 (needs 4 factors).
std::vector<Term> seed_reduced_cubic();
// "A^2B, AB^2" etc. -> terms (letters as in term_name); throws naming the bad token.
std::vector<Term> parse_terms(const std::string& list, size_t k);

struct AnovaRow {
  std::string source;
  double ss = 0, df = 0, ms = 0, f = 0, p = 1;
  bool has_f = false;
};

struct RunDiagnostics {
  double actual, predicted, residual, leverage, student_ext, cooks;
  bool flagged;
};

struct Fit {
  std::vector<std::string> factor_letters;
  std::vector<Term> terms;
  std::vector<double> coef;        // coded units, one per term
  std::vector<double> coef_actual; // actual units (empty when the term set is not closed under shifts)
  std::vector<Factor> factors;
  std::vector<AnovaRow> anova;     // Model, each term, Residual, Lack of fit, Pure error, Cor total
  double r2 = 0, r2_adj = 0, r2_pred = 0, cv_percent = 0, adeq_precision = 0, mean = 0, sd = 0, press = 0;
  std::vector<RunDiagnostics> runs;
  double predict_coded(const std::vector<double>& x) const;
  double predict_actual(const std::vector<double>& a) const;
  std::string equation_coded(int digits = 4) const;
  std::string anova_table() const;  // aligned text like the seed's Table 5
};

// Least squares of y on the terms at the coded points x (runs x factors). Throws when the terms are
// not estimable from these runs (a singular design matrix), naming the aliased term.
Fit fit_response(const std::vector<Factor>& factors, const std::vector<std::vector<double>>& x,
                 const std::vector<double>& y, const std::vector<Term>& terms);

// The coefficients alone (pivoted QR least squares; as many runs as terms interpolates), for the
// many small surfaces of the loop's recalibration (one per measured sample). NaN coefficients
// when the terms are not estimable from these runs.
std::vector<double> least_squares(const std::vector<std::vector<double>>& x, const std::vector<double>& y,
                                  const std::vector<Term>& terms);
// Term t at coded point x; a surface's value is the sum of coef[k] term_value(terms[k], x).
double term_value(const Term& t, const std::vector<double>& x);

}  // namespace dibble::calibration
