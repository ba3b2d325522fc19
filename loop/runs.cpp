#include "runs.h"
#include "atomic_file.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <toml++/toml.h>

#include "campaign.h"
#include "csv.h"
#include "experiment_type.h"
#include "scenario.h"

namespace dibble::loop {

using app::load_scenario;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> joined(std::initializer_list<std::vector<std::string>> parts) {
  std::vector<std::string> v;
  for (const auto& p : parts) v.insert(v.end(), p.begin(), p.end());
  return v;
}

const std::vector<std::string> kQuiet{"run.progress_interval=0"};
// Replicate packings of the scatter estimate: with the model's own, 6 runs, 5 degrees of freedom
// per sample (before pooling). With 2 (3 runs) the estimate's error was the largest part of the
// diagnosis' null on DEM data: its tests must allow for it (noise_model.h) and lose power.
constexpr int kReplicates = kScatterReplicates;
constexpr size_t kWindow = 8;   // samples either side of the local scatter

std::string beds_dir(const LoopOptions& o) { return o.beds.empty() ? o.out + "/beds" : o.beds; }
void forget_kept_scatter(const LoopOptions& o, const std::string& experiment);  // below, with the kept scatter

std::string bed_checkpoint(const LoopOptions& o, const Experiment& e) {
  const std::string dir = beds_dir(o) + "/cases/" + e.name;
  std::vector<std::string> found;
  for (const auto& f : fs::directory_iterator(dir))
    if (f.path().filename().string().rfind("checkpoint_", 0) == 0 && f.path().extension() == ".h5") found.push_back(f.path().string());
  if (found.empty())
    throw std::runtime_error("experiment '" + e.name + "': its scenario " + e.scenario + " wrote no checkpoint before the test "
                             "(in " + dir + "); set run.checkpoint_at to the end of settling");
  std::sort(found.begin(), found.end());
  return found.front();
}

std::vector<std::string> test_args(const Experiment& e) { return e.type_of().run_args(e); }

// The type's results version as a mark in ids and bed records; none at 1, so the ids of the runs
// of types never changed stay as they were.
std::string results_mark(const Experiment& e) {
  const int v = e.type_of().results_version();
  return v > 1 ? "results-version=" + std::to_string(v) : "";
}

// The same mark in the run's folder (notes.txt), so a reader of the pool's folders (a report
// script) can tell a run of this dibble from one of an earlier version: the id's hash holds it,
// the command line does not.
std::vector<std::string> results_notes(const Experiment& e) {
  return results_mark(e).empty() ? std::vector<std::string>{} : std::vector<std::string>{results_mark(e)};
}

void run_cases(const std::string& dir, const std::vector<calibration::CampaignCase>& cases, const LoopOptions& o,
               std::ostream& log, bool pool = false) {
  calibration::CampaignSpec spec;
  spec.keyed_by_content = pool;
  spec.dir = dir;
  spec.program = calibration::this_program();
  spec.cases = cases;
  spec.jobs = o.jobs;
  spec.executor = o.executor;
  spec.threads = o.threads;
  spec.progress_interval = 30;
  for (const auto& r : calibration::run_campaign(spec, log))
    if (r.state == calibration::CaseResult::State::Failed || r.state == calibration::CaseResult::State::Interrupted)
      throw std::runtime_error("run " + r.id + " did not finish (exit code " + std::to_string(r.exit_code) + "); see " + r.dir +
                               "/log.txt. Rerun the same command to resume: finished runs are kept.");
}

// Which model made a bed: beside the bed's case folder, not in it (a case's files are what its
// done marker's content hash covers, and this is written after the case finished).
std::string bed_model_file(const LoopOptions& o, const std::string& bed) { return beds_dir(o) + "/models/" + bed + ".txt"; }

std::string bed_key(const Experiment& e, const std::vector<std::string>& overrides) {
  std::string k;
  for (const auto& x : overrides) k += x + "\n";
  if (!results_mark(e).empty()) k += results_mark(e) + "\n";
  return k;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return f ? ss.str() : "";
}

// The bed run is this model's own run when the same overrides made it.
bool bed_is_model_run(const LoopOptions& o, const Experiment& e, const ModelVersion& m) {
  const std::string key = bed_key(e, joined({m.overrides_for(e), kQuiet}));
  return read_text(bed_model_file(o, e.name)) == key;
}

// A settled bed whose record names another results version than the type's (none: 1) was made by a
// dibble that computed the experiment differently: it is nobody's bed now.
bool bed_is_stale(const LoopOptions& o, const Experiment& e) {
  const std::string rec = read_text(bed_model_file(o, e.name));
  const auto at = rec.find("results-version=");
  const std::string was = at == std::string::npos ? "" : rec.substr(at, rec.find('\n', at) - at);
  return was != results_mark(e);
}

void make_beds(const std::vector<Experiment>& ex, const ModelVersion& m, const LoopOptions& o, std::ostream& log) {
  // Only the beds not settled yet: a bed once settled stays the bed of the model that settled it
  // (bed_model_file), whichever model or experiment set a later call brings.
  std::vector<calibration::CampaignCase> cases;
  std::map<std::string, const Experiment*> by_name;
  for (const auto& e : ex) {
    if (!e.type_of().has_bed()) continue;
    const std::string dir = beds_dir(o) + "/cases/" + e.name;
    if (calibration::case_done(dir) && bed_is_stale(o, e)) {
      log << "the bed of experiment '" << e.name << "' in " << dir << " was settled by a dibble that computed type '" << e.type
          << "' otherwise (now results version " << e.type_of().results_version() << ", experiment_type.h): settled again\n";
      fs::remove_all(dir);
      forget_kept_scatter(o, e.name);  // made of the earlier dibble's runs too
    }
    if (!calibration::case_done(dir)) {
      cases.push_back({e.name, joined({m.overrides_for(e), kQuiet}), {"run", e.scenario}, results_notes(e)});
      by_name[e.name] = &e;
    }
  }
  if (cases.empty()) return;
  log << "settling the beds (model " << m.name << ") in " << beds_dir(o) << "\n";
  // The folder gathers the beds of every call (a campaign that adds cases, as the runs' pool):
  // planting cases compared one at a time in one --out each add theirs. (Until 2026-12-22 it held
  // one experiment set's beds, and a compare of another set there was refused.)
  // Each record is written before its bed is settled: a bed counts only once its case is done, so a
  // record whose bed is not done yet is harmless, and a settle interrupted between one bed's finish
  // and the campaign's end leaves that bed with its model (it was written after the whole campaign
  // until 2026-12-22: an interrupted call left done beds no model owned, refused under --from-beds).
  // A bed not done is settled again by whichever model comes next, which rewrites its record here.
  fs::create_directories(beds_dir(o) + "/models");
  for (const auto& c : cases) write_file_atomically(bed_model_file(o, c.id), bed_key(*by_name.at(c.id), c.overrides));
  run_cases(beds_dir(o), cases, o, log, true);
}

// A finished run of the same content under another variant's name: the pool's id is
// EXPERIMENT.VARIANT-HASH and the hash alone names what ran (the case's arguments and overrides);
// the variant's name is a label. So recalibrate's verification at the optimum takes the
// correction run made there, and one diagnosis' probe another's. The command file is checked too
// (the hash has 32 bits). "" when there is none.
class PoolTwins {
 public:
  explicit PoolTwins(std::string cases) : cases_(std::move(cases)) {}
  std::string find(const std::string& experiment, const calibration::CampaignCase& c) {
    const std::string hash = c.id.substr(c.id.rfind('-') + 1);
    if (!listed_) list();
    const auto it = by_hash_.find(hash);
    if (it == by_hash_.end()) return "";
    std::string sets;
    for (const auto& o : c.overrides) sets += " --set " + o;
    std::string args;
    for (const auto& a : c.args) args += " " + a;
    for (const auto& name : it->second) {
      if (name == c.id || name.rfind(experiment + ".", 0) != 0) continue;
      const std::string dir = cases_ + "/" + name;
      std::ifstream f(dir + "/command.txt");
      std::stringstream ss;
      ss << f.rdbuf();
      std::string cmd = ss.str();
      while (!cmd.empty() && (cmd.back() == '\n' || cmd.back() == ' ')) cmd.pop_back();
      const bool same = cmd.size() >= sets.size() && cmd.compare(cmd.size() - sets.size(), sets.size(), sets) == 0 &&
                        cmd.find(args + " --out " + dir + " ") != std::string::npos;
      if (same && calibration::case_done(dir)) return dir;
    }
    return "";
  }

 private:
  void list() {
    listed_ = true;
    std::error_code ec;
    for (const auto& f : fs::directory_iterator(cases_, ec)) {  // no pool yet: no twins
      const std::string name = f.path().filename().string();
      const auto dash = name.rfind('-');
      if (dash != std::string::npos) by_hash_[name.substr(dash + 1)].push_back(name);
    }
  }
  std::string cases_;
  bool listed_ = false;
  std::map<std::string, std::vector<std::string>> by_hash_;
};

}  // namespace

std::string pool_run_id(const std::string& prefix, const Experiment& e, std::vector<std::string> args,
                        const std::vector<std::string>& overrides) {
  if (!results_mark(e).empty()) args.push_back(results_mark(e));
  return calibration::content_id(prefix, args, overrides);
}

std::vector<Response> run_variants(const std::vector<Experiment>& ex, const ModelVersion& m, const std::vector<Variant>& v,
                                   const LoopOptions& o, const std::string& batch, std::ostream& log) {
  // --from-beds continues every variant from the model's own settled beds (checked before any
  // bed is settled: a refusal costs nothing). A bed another model
  // version settled (the folder's first model) would make the baseline a hybrid, this model's
  // parameters on that model's soil from the checkpoint on, which none of its runs from t = 0
  // (its replicates, its compare) is: a probe's difference would not be the candidate's alone.
  if (o.from_beds)
    for (const auto& e : ex)
      if (e.type_of().has_bed() && calibration::case_done(beds_dir(o) + "/cases/" + e.name) && !bed_is_stale(o, e) &&
          !bed_is_model_run(o, e, o.beds_settled_by ? *o.beds_settled_by : m))
        throw std::invalid_argument("--from-beds: the bed of experiment '" + e.name + "' in " + beds_dir(o) +
                                    (fs::exists(bed_model_file(o, e.name))
                                         ? " was settled by another model version (its overrides: " + bed_model_file(o, e.name) + ")"
                                         : " has no record of the model that settled it (" + bed_model_file(o, e.name) +
                                               " is missing: e.g. a bed settled before 2026-12-22 by a call that then failed)") +
                                    ", not by " + m.name + "; its runs would continue from another soil. Give " + m.name +
                                    " beds of its own (--beds FOLDER: settled there on first use) or leave --from-beds out");
  make_beds(ex, m, o, log);
  std::vector<calibration::CampaignCase> cases;
  auto from_bed = [&](const Experiment& e, const Variant& x) {
    return x.id == "base" && e.type_of().has_bed() && bed_is_model_run(o, e, m);
  };
  // Every run lives in the pool OUT/runs under an id naming its content: a run that another
  // command (or another diagnosis) already made is reused, never repeated.
  std::map<std::pair<std::string, std::string>, std::string> dir_of;  // (experiment, variant) -> run folder
  PoolTwins twins(o.out + "/runs/cases");
  for (const auto& x : v)
    for (const auto& e : ex) {
      if (from_bed(e, x)) {
        dir_of[{e.name, x.id}] = beds_dir(o) + "/cases/" + e.name;
        continue;
      }
      if (!x.only_types.empty() && std::find(x.only_types.begin(), x.only_types.end(), e.type) == x.only_types.end()) {
        dir_of[{e.name, x.id}] = "";  // the model's own run (resolved below)
        continue;
      }
      std::vector<std::string> args = test_args(e);
      if (e.type_of().has_bed() && !x.fresh_packing && (o.from_beds || (x.from_bed && bed_is_model_run(o, e, m)))) args.insert(args.end(), {"--from", bed_checkpoint(o, e)});
      const auto more = x.by_experiment.count(e.name) ? x.by_experiment.at(e.name) : std::vector<std::string>{};
      const auto over = joined({m.overrides_for(e), x.sets, more, kQuiet});
      const std::string id = pool_run_id(e.name + "." + x.id, e, args, over);
      dir_of[{e.name, x.id}] = o.out + "/runs/cases/" + id;
      calibration::CampaignCase cc{id, over, args, results_notes(e)};
      if (!calibration::case_done(dir_of[{e.name, x.id}])) {
        const std::string twin = twins.find(e.name, cc);
        if (!twin.empty()) {
          dir_of[{e.name, x.id}] = twin;
          continue;
        }
      }
      cases.push_back(cc);
    }
  if (!cases.empty()) {
    log << batch << ": " << cases.size() << " runs (pool " << o.out << "/runs)\n";
    run_cases(o.out + "/runs", cases, o, log, true);
  }
  auto run_dir = [&](const Experiment& e, const Variant& x) {
    const std::string d = dir_of.at({e.name, x.id});
    if (!d.empty()) return d;
    const Variant self{"base", {}};  // the variant does not act on this experiment type
    if (from_bed(e, self)) return beds_dir(o) + "/cases/" + e.name;
    const auto over = joined({m.overrides_for(e), kQuiet});
    const std::string id = pool_run_id(e.name + ".base", e, test_args(e), over);
    if (!calibration::case_done(o.out + "/runs/cases/" + id))
      run_cases(o.out + "/runs", {{id, over, test_args(e), results_notes(e)}}, o, log, true);
    return o.out + "/runs/cases/" + id;
  };
  std::vector<Response> out;
  // What the runs say against their own results (ExperimentType::run_warnings): the first such run
  // of each experiment in full, then how many of its runs did.
  std::set<std::string> read;
  std::map<std::string, std::pair<int, int>> flagged;  // experiment -> (runs with warnings, runs read)
  for (const auto& x : v) {
    Response r;
    for (const auto& e : ex) {
      const std::string d = run_dir(e, x);
      auto c = read_channels(e, d);
      r.insert(r.end(), c.begin(), c.end());
      if (!read.insert(d).second) continue;
      const auto w = e.type_of().run_warnings(e, d);
      auto& [bad, all] = flagged[e.name];
      ++all;
      if (w.empty()) continue;
      if (bad++ == 0)
        for (const auto& line : w) log << "warning: experiment '" << e.name << "' (" << d << "): " << line << "\n";
    }
    out.push_back(r);
  }
  for (const auto& [name, n] : flagged)
    if (n.first > 0)
      log << "warning: experiment '" << name << "': " << n.first << " of " << n.second
          << " runs read here doubt their own result (above: the first): the model's numbers from them are not the quantity "
             "the experiment measures\n";
  return out;
}

namespace {

// Local standard deviation over realisations: per sample the variance (n - 1 dof), averaged over
// +-kWindow samples.
std::vector<double> local_spread(const std::vector<const std::vector<double>*>& runs) {
  const size_t n = runs.front()->size();
  std::vector<double> var(n, NAN), out(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    double mean = 0, sq = 0;
    bool finite = true;
    for (auto* r : runs) finite &= std::isfinite((*r)[i]), mean += (*r)[i] / runs.size();
    for (auto* r : runs) sq += ((*r)[i] - mean) * ((*r)[i] - mean);
    if (finite) var[i] = sq / (runs.size() - 1);
  }
  for (size_t i = 0; i < n; ++i) {
    double sum = 0;
    int k = 0;
    for (size_t j = i > kWindow ? i - kWindow : 0; j <= i + kWindow && j < n; ++j)
      if (std::isfinite(var[j])) sum += var[j], ++k;
    out[i] = k ? std::sqrt(sum / k) : 0.0;
  }
  return out;
}

}  // namespace

std::vector<double> spread_dof(const std::vector<double>& t, double tau, int runs, int window) {
  // Each sample's variance over `runs` realisations has m = runs - 1 degrees of freedom; the mean
  // of K of them, correlated as the squares of Gaussians of correlation rho (corr = rho^2, rho =
  // exp(-|dt| / tau)), has the variance of a chi2 estimate with nu = m K^2 / sum_jk rho_jk^2
  // (Satterthwaite's effective degrees of freedom; Satterthwaite 1946, Biometrics Bull. 2:110).
  const size_t n = t.size(), w = static_cast<size_t>(window);
  std::vector<double> nu(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t a = i > w ? i - w : 0, b = std::min(n, i + w + 1);
    double sum = 0;
    for (size_t j = a; j < b; ++j)
      for (size_t k = a; k < b; ++k) {
        const double r = tau > 0 ? std::exp(-std::fabs(t[j] - t[k]) / tau) : (j == k);
        sum += r * r;
      }
    const double kk = static_cast<double>(b - a);
    nu[i] = (runs - 1) * kk * kk / sum;
  }
  return nu;
}

std::vector<double> scatter_dof(const std::vector<double>& t, double tau) {
  return spread_dof(t, tau, kReplicates + 1, static_cast<int>(kWindow));
}

// The model on other packings: replicate r has every factory's seed + 1000 r, from t = 0 (never
// from a bed: a new packing is the point). One set of runs for the scatter of a diagnosis, the
// noise reference and the ensemble of compare: the same ids in the pool, made once.
std::vector<Variant> replicate_variants(const std::vector<Experiment>& ex, const ModelVersion& m,
                                        const std::vector<std::string>& extra_sets, int replicates) {
  std::vector<Variant> v;
  std::vector<std::string> types;
  auto own_seed = [&](const Experiment& e) { return !e.type_of().packing_sets(e, m.overrides_for(e), 1).empty(); };
  for (const auto& e : ex)
    if (e.type_of().has_bed() || own_seed(e)) types.push_back(e.type);
  if (types.empty()) return v;  // no experiment can be packed again
  for (int r = 1; r <= replicates; ++r) {
    // A type that can be packed neither way takes the model's own run, which is the right one
    // only without extra sets; with them it runs again (the same run: no spread).
    Variant x{"rep" + std::to_string(r), extra_sets, extra_sets.empty() ? types : std::vector<std::string>{}};
    x.fresh_packing = true;
    for (const auto& e : ex)
      if (e.type_of().has_bed()) {
        for (const auto& f : load_scenario(e.scenario, m.overrides_for(e)).factories)
          x.by_experiment[e.name].push_back("factories." + f.name + ".seed=" + std::to_string(f.seed + 1000 * r));
      } else {  // the lab tests pack their own soil: their seed (repose, shear)
        for (const auto& s : e.type_of().packing_sets(e, m.overrides_for(e), r)) x.by_experiment[e.name].push_back(s);
      }
    v.push_back(x);
  }
  return v;
}

namespace {

std::string scatter_cache(const LoopOptions& o) { return beds_dir(o) + "/scatter-" + std::to_string(kReplicates + 1) + "runs.csv"; }

// The model scatter kept with the beds: "experiment,channel" -> per sample (empty: none kept).
std::map<std::string, std::vector<double>> read_kept(const LoopOptions& o) {
  const std::string cache = scatter_cache(o);
  std::map<std::string, std::vector<double>> known;
  std::ifstream f(cache);
  std::string line;
  std::getline(f, line);
  for (int row = 2; std::getline(f, line); ++row) {
    const auto c = split_csv(line);
    if (c.size() == 4) known[c[0] + "," + c[1]].push_back(parse_number(c[3], cache + ":" + std::to_string(row)));
  }
  return known;
}

void write_kept(const LoopOptions& o, const std::map<std::string, std::vector<double>>& kept) {
  std::ostringstream out;
  out.precision(17);  // read back exactly: a cached scatter gives the same fits as a fresh one
  out << "experiment,channel,sample,scatter\n";
  for (const auto& [key, values] : kept)
    for (size_t i = 0; i < values.size(); ++i) out << key << "," << i << "," << values[i] << "\n";
  fs::create_directories(beds_dir(o));  // lab tests alone settle no beds: the folder may not exist yet
  write_file_atomically(scatter_cache(o), out.str());
}

// ... on base's channels; empty when it is not there (or lacks one).
Scatter kept_scatter(const Response& base, const LoopOptions& o) {
  const auto known = read_kept(o);
  Scatter s(base.size());
  for (size_t k = 0; k < base.size(); ++k) {
    auto it = known.find(base[k].experiment + "," + base[k].channel);
    if (it == known.end() || it->second.size() != base[k].t.size()) return {};
    s[k] = it->second;
  }
  return s;
}

void forget_kept_scatter(const LoopOptions& o, const std::string& experiment) {
  auto kept = read_kept(o);
  const auto before = kept.size();
  std::erase_if(kept, [&](const auto& kv) { return kv.first.rfind(experiment + ",", 0) == 0; });
  if (kept.size() != before) write_kept(o, kept);
}

}  // namespace

Scatter model_scatter(const std::vector<Experiment>& ex, const ModelVersion& m, const Response& base, const LoopOptions& o,
                      std::ostream& log) {
  if (!o.scatter) return {};
  // Kept with the beds: every model version compared on them is judged with the same uncertainty.
  const std::string cache = scatter_cache(o);
  Scatter s = kept_scatter(base, o);
  if (!s.empty()) {
    log << "model scatter: from " << cache << "\n";
    return s;
  }
  s.assign(base.size(), {});
  log << "model scatter: " << kReplicates << " replicate packings (factory seeds + 1000, ..., + " << 1000 * kReplicates << "), model "
      << m.name << "\n";
  const auto variants = replicate_variants(ex, m, {}, kReplicates);
  if (variants.empty()) return Scatter();  // nothing to replicate: the stated uncertainty alone
  const auto reps = run_variants(ex, m, variants, o, "replicates", log);
  // The channels kept for other experiments stay (a planting diagnosis after the lab tests' compare
  // must not make the lab tests' scatter again).
  auto kept = read_kept(o);
  for (size_t c = 0; c < base.size(); ++c) {
    std::vector<const std::vector<double>*> runs{&base[c].model};
    for (const auto& r : reps) runs.push_back(&r[c].model);
    s[c] = local_spread(runs);
    kept[base[c].experiment + "," + base[c].channel] = s[c];
  }
  write_kept(o, kept);
  return s;
}

Response ensemble_response(const std::vector<Experiment>& ex, const ModelVersion& m, const std::vector<std::string>& extra_sets,
                           const LoopOptions& o, const std::string& batch, std::ostream& log, int replicates) {
  std::vector<Variant> v{{extra_sets.empty() ? "base" : "fit", extra_sets}};
  if (o.scatter)
    for (auto& x : replicate_variants(ex, m, extra_sets, replicates)) v.push_back(x);
  auto resp = run_variants(ex, m, v, o, batch, log);
  Response out = resp.front();
  if (resp.size() == 1) {
    add_scatter(out, model_scatter(ex, m, out, o, log));
    return out;
  }
  // The spread of a few realisations is a poor estimate (with 3 packings, 2 degrees of freedom per
  // sample: a scalar's sigma can come out at a third of the truth, and a |z| <= 2 check then fails
  // one time in five when the model is right). It is pooled, weighted by degrees of freedom, with
  // the model scatter kept with the beds (model_scatter: 6 packings, made once and reused by every
  // later compare, recalibration and diagnosis):
  //   s^2 = ((n - 1) s_own^2 + 5 s_kept^2) / (n + 4).
  // (With extra sets, the model's own replicates are not these runs' kin: only a kept scatter is used.)
  const Scatter kept = extra_sets.empty() ? model_scatter(ex, m, out, o, log) : kept_scatter(out, o);
  for (size_t c = 0; c < out.size(); ++c) {
    std::vector<const std::vector<double>*> runs;
    for (const auto& r : resp) runs.push_back(&r[c].model);
    const auto s = local_spread(runs);
    const double n = static_cast<double>(runs.size());
    for (size_t i = 0; i < out[c].model.size(); ++i) {
      double mean = 0;
      for (auto* r : runs) mean += (*r)[i] / n;
      out[c].model[i] = mean;
      double var = s[i] * s[i];
      if (!kept.empty() && i < kept[c].size())
        var = ((n - 1) * var + kReplicates * kept[c][i] * kept[c][i]) / (n - 1 + kReplicates);
      out[c].sigma[i] = std::sqrt(out[c].sigma[i] * out[c].sigma[i] + var / n);
    }
  }
  log << "model: the mean over " << resp.size() << " packings" << (kept.empty() ? "" : " (their spread pooled with the kept scatter)")
      << "\n";
  return out;
}

Scatter point_mean_scatter(const std::vector<Response>& runs, const std::vector<size_t>& point_of, size_t points,
                           Scatter* dof) {
  std::vector<size_t> count(points, 0);
  for (const size_t p : point_of) ++count[p];
  if (runs.empty() || *std::max_element(count.begin(), count.end()) < 2) return {};
  const Response& shape = runs.front();
  Scatter out(shape.size()), nu(shape.size());
  for (size_t c = 0; c < shape.size(); ++c) {
    out[c].assign(shape[c].model.size(), 0.0);
    nu[c].assign(shape[c].model.size(), 0.0);
    for (size_t i = 0; i < shape[c].model.size(); ++i) {
      std::vector<double> sum(points, 0.0);
      std::vector<size_t> n(points, 0);
      for (size_t v = 0; v < runs.size(); ++v) {
        const double y = runs[v][c].model[i];
        if (!std::isfinite(y)) continue;
        sum[point_of[v]] += y, ++n[point_of[v]];
      }
      double ss = 0, df = 0;
      for (size_t v = 0; v < runs.size(); ++v) {
        const double y = runs[v][c].model[i];
        const size_t p = point_of[v];
        if (std::isfinite(y) && n[p] > 1) ss += (y - sum[p] / n[p]) * (y - sum[p] / n[p]);
      }
      for (size_t p = 0; p < points; ++p)
        if (n[p] > 1) df += static_cast<double>(n[p] - 1);
      const double per_mean = static_cast<double>(count[point_of.front()]);
      out[c][i] = df > 0 ? std::sqrt(ss / df / per_mean) : 0.0;
      nu[c][i] = df;
    }
  }
  if (dof) *dof = nu;
  return out;
}

Response replicate_response(const std::vector<Experiment>& ex, const ModelVersion& m, const LoopOptions& o, std::ostream& log) {
  // Experiments without a bed (repose, shear: their own packings) take the model's own run: no
  // difference, no packing noise estimated for them; the others keep theirs.
  const auto v = replicate_variants(ex, m, {}, 1);
  if (v.empty()) return {};
  return run_variants(ex, m, v, o, "replicates", log).front();
}

void add_scatter(Response& r, const Scatter& s) {
  if (s.empty()) return;
  for (size_t k = 0; k < r.size(); ++k)
    for (size_t i = 0; i < r[k].sigma.size(); ++i) r[k].sigma[i] = std::sqrt(r[k].sigma[i] * r[k].sigma[i] + s[k][i] * s[k][i]);
}

}  // namespace dibble::loop
