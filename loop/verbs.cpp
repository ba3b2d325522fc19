// The loop's verbs: compare, diagnose, history (recalibrate.cpp, synthesize.cpp).
#include "verbs.h"
#include "atomic_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "csv.h"
#include "diagnose.h"
#include "ensemble_check.h"
#include "ledger.h"
#include "misfit_table.h"
#include "plot.h"
#include "session.h"

namespace dibble::loop {
namespace fs = std::filesystem;

namespace {

// The diagnosis' verdict is a prediction: each candidate's response is fitted from probe runs near
// the model, and what the selected ones do together is extrapolated from those fits (docs/loop.md,
// "The verdict is a prediction"). Its proposed model is then run as dibble compare runs a model
// (its own packing and two others, their mean, the same run ids: a later compare reuses them), and
// the chi-square of those runs against the measurements, on n - k degrees of freedom (k values were
// fitted to the same n samples; Press et al., Numerical Recipes, sect. 15.1), is the measurement of
// the verdict. An EXPLAINED that the runs reject at the diagnosis' own alpha is withdrawn: the
// verdict says NOT CONFIRMED and what the prediction was; any other verdict gets the runs' numbers.
// With --from-beds the probes continued from the diagnosed model's beds; so does the proposed
// model's own packing here (its other two packings run from t = 0). With --ledger the runs'
// errors are recorded as the proposed model's (the error after, beside the diagnosed model's).
void check_by_runs(Diagnosis& d, const ModelVersion& m, const ModelVersion& next, const std::vector<Experiment>& ex,
                   const LoopOptions& o, const Request& c, const std::string& dir, std::ostream& log) {
  log << "\nchecking the diagnosis by runs of its proposed model " << next.name << " (as dibble compare: the mean of its packings"
      << (o.from_beds ? "; its own packing continues from " + m.name + "'s beds, as the probes did" : std::string()) << ")\n";
  LoopOptions oc = o;
  if (o.from_beds) oc.beds_settled_by = &m;
  const Response r = ensemble_response(ex, next, {}, oc, "check-" + next.name, log);
  size_t n = 0;
  const double chi2 = total_chi2(r, &n);
  const RunCheck rc = run_check(chi2, n, d.r.selected.size(), c.alpha);
  std::ostringstream t;
  t << misfit_text(misfit_table(r)) << "\nmodel " << next.name << ", run (the diagnosis' check): " << rc.numbers << "\n";
  write_file_atomically(dir + "/check.txt", t.str());
  log << t.str();
  if (!c.ledger.empty()) report(r, next, c, ex, dir + "/check", log);  // compare's files and the ledger's row
  d.r.verdict = checked_verdict(d.r.verdict, rc, c.alpha);
}

// A NOTHING MISSING is the diagnosis' judgement of one run (ensemble_check.h): checked by the mean
// of the packings its scatter was made with (the same run ids: nothing runs again), under its own
// noise model with the packing scatter over sqrt(N). A rejection withdraws it (NOT CONFIRMED).
void check_by_packings(Diagnosis& d, const ModelVersion& m, const std::vector<Experiment>& ex, const LoopOptions& o,
                       const Request& c, const std::string& dir, std::ostream& log) {
  const auto variants = replicate_variants(ex, m, {}, kScatterReplicates);
  if (!o.scatter || variants.empty()) return;  // one packing is all there is
  log << "\nchecking the NOTHING MISSING by the mean of the model's " << variants.size() + 1
      << " packings (the runs its packing scatter was made with)\n";
  const auto reps = run_variants(ex, m, variants, o, "check-" + m.name, log);
  Vec sum = d.samples.y0, count(sum.size(), 1.0);
  for (size_t i = 0; i < sum.size(); ++i)
    if (!std::isfinite(sum[i])) sum[i] = 0, count[i] = 0;
  for (const auto& r : reps) {
    size_t i = 0;
    for (const auto& ch : r)
      for (double y : ch.model) {
        if (i < sum.size() && std::isfinite(y)) sum[i] += y, count[i] += 1;
        ++i;
      }
    if (i != sum.size()) throw std::logic_error("diagnose: a replicate's response has another size than the baseline's");
  }
  Vec mean(sum.size());
  for (size_t i = 0; i < sum.size(); ++i) mean[i] = count[i] > 0 ? sum[i] / count[i] : NAN;
  const EnsembleCheck k = ensemble_check(d.samples.d, mean, d.samples.where, d.noise, static_cast<int>(reps.size() + 1), c.alpha,
                                         d.null_draws, 0x5EED0F5ull);
  const std::string t = ensemble_check_text(k);
  write_file_atomically(dir + "/check.txt", t);
  log << t;
  d.r.verdict = packings_verdict(d.r.verdict, k, c.alpha);
}

}  // namespace

int compare(const Request& c, std::ostream& log) {
  const auto [ex, m, o] = open_session(c);
  const Response r = ensemble_response(ex, m, {}, o, "compare-" + m.name, log);
  const std::string dir = c.out + "/compare-" + m.name + folder_suffix(c);
  report(r, m, c, ex, dir, log);
  log << "wrote " << dir << "/compare.csv, compare.txt, overlay.csv, compare.png\n";
  return 0;
}

int diagnose(const Request& c, std::ostream& log) {
  const auto [ex, m, o] = open_session(c);
  DiagnoseOptions dopt;
  for (const auto& r : c.ranges) {
    const auto eq = r.find('='), colon = r.find(':', eq);
    if (eq == std::string::npos || colon == std::string::npos)
      throw std::invalid_argument("--range " + r + ": expected NAME=LO:HI (an effect: sjkr=0:2e5; a parameter: soil-soil.friction=0.3:0.8)");
    const double lo = parse_number(r.substr(eq + 1, colon - eq - 1), "--range " + r + ": LO"),
                 hi = parse_number(r.substr(colon + 1), "--range " + r + ": HI");
    if (!(hi > lo)) throw std::invalid_argument("--range " + r + ": HI must exceed LO");
    dopt.ranges[r.substr(0, eq)] = {lo, hi};
  }
  if (!(c.alpha > 0 && c.alpha < 0.5)) throw std::invalid_argument("--alpha " + std::to_string(c.alpha) + ": the false-alarm rate must lie in (0, 0.5)");
  if (c.max_effects < 1) throw std::invalid_argument("--max-effects must be at least 1");
  dopt.only = c.candidates, dopt.alpha = c.alpha, dopt.max_selected = c.max_effects;
  // Enough simulations of the null to resolve its 1 - alpha quantile (at least 20 draws beyond it).
  dopt.null_draws = std::max(1000, static_cast<int>(std::ceil(20 / c.alpha)));
  Response base;
  Diagnosis d = loop::diagnose(ex, m, o, dopt, log, &base);
  const std::string dir = c.out + "/diagnose-" + m.name + folder_suffix(c);
  fs::create_directories(dir);
  write_file_atomically(dir + "/diagnosis.csv", diagnosis_csv(d));
  write_file_atomically(dir + "/remaining.csv", remaining_csv(d));
  write_file_atomically(dir + "/signatures.csv", signatures_csv(d, base));
  fs::remove(dir + "/next_model.toml");  // a previous diagnosis' answer is not this one's
  fs::remove(dir + "/check.txt");
  fs::remove_all(dir + "/check");
  // A model is proposed when the selected candidates are the answer or most of it; never when the
  // misfit stays unexplained, nor when the data cannot test them (UNDETERMINED: one answer of many).
  const bool propose = !d.r.selected.empty() && !d.r.undetermined && d.r.verdict.rfind("UNEXPLAINED", 0) != 0;
  std::string next_path;
  if (propose) {
    ModelVersion next = next_model(d, m, ex);
    std::string added;
    for (size_t k : d.r.selected) added += "+" + (d.candidates[k].parameter() ? d.candidates[k].param : d.candidates[k].effect);
    next.name = c.name.empty() ? m.name + added : c.name;
    next.fitted_to = data_label(c);
    next_path = dir + "/next_model.toml";
    save_model(next, next_path);
    if (!c.no_check) {
      // The prediction first, so that a check killed midway leaves a readable diagnosis (the
      // rerun reuses every finished run and replaces it).
      Diagnosis pending = d;
      pending.r.verdict += ". (Predicted from the probe runs; being checked by runs of the proposed model.)";
      write_file_atomically(dir + "/diagnosis.txt", diagnosis_text(pending));
      check_by_runs(d, m, next, ex, o, c, dir, log);
    }
  }
  if (!propose && !c.no_check && d.r.verdict.rfind("NOTHING MISSING", 0) == 0) {
    Diagnosis pending = d;  // readable if the check stops midway (a rerun reuses its runs)
    pending.r.verdict += ". (Being checked by the mean of the model's packings.)";
    write_file_atomically(dir + "/diagnosis.txt", diagnosis_text(pending));
    check_by_packings(d, m, ex, o, c, dir, log);
  }
  if (!c.ledger.empty() && (!propose || c.no_check))  // the ledger records runs, never a prediction
    log << "ledger " << c.ledger << ": nothing recorded (" << (propose ? "--no-check: the proposed model was not run" : "no model proposed")
        << ")\n";
  const std::string text = diagnosis_text(d);
  write_file_atomically(dir + "/diagnosis.txt", text);
  log << "\n" << text;
  if (d.r.undetermined)
    log << "no model proposed: the data cannot test the values fitted to them (UNDETERMINED above)\n";
  if (propose) {
    std::string only;
    for (const auto& x : c.only) only += (only.empty() ? " --only " : ",") + x;
    log << "the model with it: " << next_path << "\n";
    if (c.no_check)
      log << "the verdict above is predicted from the probe runs, not run (--no-check): check it by runs with\n  dibble compare "
          << c.measurements << only << " --model " << next_path << " --out " << c.out
          << "\n(the same --out pools its runs), or refine it with dibble recalibrate\n";
    else
      log << "its runs: " << dir << "/check.txt (dibble compare " << c.measurements << only << " --model " << next_path
          << " --out " << c.out << " reuses them)\n";
  }
  experiments::plot_with("plot_diagnosis.py", dir, log);
  return 0;
}

int history(const std::string& ledger, std::ostream& log) {
  log << history_text(ledger);
  experiments::plot_with("plot_history.py", ledger, log);
  log << "plot: " << ledger << "/history.png\n";
  return 0;
}

}  // namespace dibble::loop
