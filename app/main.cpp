// dibble: rotary duckbill planter in soil, multibody + DEM. Command-line entry point.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>

#include "commands.h"
#include "experiment_type.h"
#include "measurements.h"
#include "mesh_shapes.h"
#include "dibble_version.h"
#include "h5_writer.h"
#include "scenario.h"

int main(int argc, char** argv) {
  using namespace dibble::app;
  dibble::dem::hdf5_process_setup();
  CLI::App app{"dibble " DIBBLE_VERSION ": rotary duckbill planter in soil (multibody + DEM)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(DIBBLE_VERSION " (" DIBBLE_GIT ")"));

  // Where a campaign's runs go (issue #18): this machine, or a Slurm cluster.
  struct {
    std::string kind, file, partition, time, mem, account;
    std::vector<std::string> sbatch;
  } exe;
  auto executor_options = [&](CLI::App* c) {
    c->add_option("--executor", exe.kind, "where the runs go: local (this machine, --jobs at a time; the default) or slurm "
                                          "(job arrays through sbatch; the folder must be on a filesystem the nodes share)")
        ->check(CLI::IsMember({"local", "slurm"}));
    c->add_option("--executor-file", exe.file, "a cluster's settings: TOML with an [executor] table (kind, partition, time, "
                                               "memory, account, sbatch_options); the flags below override it");
    c->add_option("--partition", exe.partition, "slurm: sbatch --partition");
    c->add_option("--time-limit", exe.time, "slurm: sbatch --time per case (e.g. 01:30:00)");
    c->add_option("--mem", exe.mem, "slurm: sbatch --mem per case (e.g. 4G)");
    c->add_option("--account", exe.account, "slurm: sbatch --account");
    c->add_option("--sbatch-option", exe.sbatch, "slurm: a further sbatch option, as --sbatch-option=--qos=short (repeatable)");
  };
  auto executor_spec = [&]() {
    dibble::calibration::ExecutorSpec e;
    if (!exe.file.empty()) e = dibble::calibration::read_executor_file(exe.file);
    if (!exe.kind.empty()) e.kind = exe.kind;
    if (!exe.partition.empty()) e.partition = exe.partition;
    if (!exe.time.empty()) e.time_limit = exe.time;
    if (!exe.mem.empty()) e.memory = exe.mem;
    if (!exe.account.empty()) e.account = exe.account;
    e.sbatch_options.insert(e.sbatch_options.end(), exe.sbatch.begin(), exe.sbatch.end());
    if (e.kind != "slurm" && (!e.partition.empty() || !e.time_limit.empty() || !e.memory.empty() || !e.account.empty() ||
                              !e.sbatch_options.empty()))
      throw std::invalid_argument("--partition, --time-limit, --mem, --account and --sbatch-option are for --executor slurm");
    return e;
  };

  RunOptions ro;
  auto* run = app.add_subcommand("run", "run a scenario (default: the built-in coupled planting run)");
  run->add_option("scenario", ro.scenario, "scenario file, or builtin:planting / builtin:settle / builtin:bench_bed / builtin:planter");
  run->add_option("--out", ro.out, "output directory")->capture_default_str();
  run->add_option("--threads", ro.threads, "OpenMP threads")->check(CLI::Range(1, 1024))->capture_default_str();
  run->add_option("--set", ro.overrides, "override section.key=value (repeatable)");
  run->add_option("--from", ro.from, "continue from a checkpoint (OUT/checkpoint*.h5 of an earlier run of this "
                                     "scenario, or of a what-if of it: see docs/planting.md, Checkpoints)");

  std::string check_file;
  std::vector<std::string> check_over;
  auto* check = app.add_subcommand("check", "validate a scenario file without running it");
  check->add_option("file", check_file, "scenario file")->required();
  check->add_option("--set", check_over, "override section.key=value (repeatable)");

  auto* models = app.add_subcommand("models", "list every effect with its parameters and units");

  BenchOptions bo;
  auto* bench = app.add_subcommand("bench", "time the settled-bed benchmark (particle-steps per second)");
  bench->add_option("scenario", bo.scenario, "scenario")->capture_default_str();
  bench->add_option("--threads", bo.threads, "OpenMP threads")->check(CLI::Range(1, 1024))->capture_default_str();
  bench->add_option("--warmup", bo.warmup, "warm-up steps")->capture_default_str();
  bench->add_option("--steps", bo.steps, "measured steps")->capture_default_str();
  bench->add_option("--set", bo.overrides, "override section.key=value (repeatable)");

  std::string docs_path = "-";
  auto* docs = app.add_subcommand("docs", "print (or write) the scenario reference, docs/scenarios.md");
  docs->add_option("path", docs_path, "output file, - for stdout");

  auto* mesh = app.add_subcommand("mesh", "mesh tools: export meshes as files, inspect a mesh file");
  mesh->require_subcommand(1);
  MeshExportOptions mo;
  auto* mexp = mesh->add_subcommand("export", "write a scenario's mesh bodies (or one procedural shape) as files");
  mexp->add_option("scenario", mo.scenario, "scenario file whose [[bodies]] are written");
  mexp->add_option("--shape", mo.shape, "a procedural shape instead, with its default sizes (change them with --set "
                                        "meshes.0.KEY=VALUE)")
      ->check(CLI::IsMember([] {  // the registered procedural types, and the duckbill's two jaws
        auto t = dibble::dem::shapes::shape_kinds().names();
        t.push_back("jaws");
        return t;
      }()));
  mexp->add_option("--out", mo.out, "output directory (one file per body)")->capture_default_str();
  mexp->add_option("--format", mo.format, "file format")->check(CLI::IsMember({"stl", "obj", "ply", "gltf", "glb"}))
      ->capture_default_str();
  mexp->add_flag("--binary", mo.binary, "binary STL or PLY");
  mexp->add_option("--set", mo.overrides, "override section.key=value (repeatable)");
  std::string info_file;
  double info_scale = 1.0;
  auto* minfo = mesh->add_subcommand("info", "triangle count, bounds and closedness of a mesh file");
  minfo->add_option("file", info_file, "mesh file (STL, OBJ, PLY, glTF...)")->required();
  minfo->add_option("--scale", info_scale, "unit scale (0.001 for mm)")->capture_default_str();

  MechanismOptions mo2;
  auto* mech = app.add_subcommand("mechanism", "run the planter mechanism alone (no soil): kinematics, drive torque, jaw loads");
  mech->add_option("scenario", mo2.scenario, "scenario with a [mechanism] section")->capture_default_str();
  mech->add_option("--out", mo2.out, "output directory")->capture_default_str();
  mech->add_option("--set", mo2.overrides, "override section.key=value (repeatable)");

  SweepOptions so;
  auto* sweep = app.add_subcommand("sweep", "what-if study: every combination of the varied keys, from one settled-soil "
                                            "checkpoint, as parallel processes (resumable); a table and plots of the results");
  sweep->add_option("scenario", so.scenario, "scenario (default: the built-in planting run)")->capture_default_str();
  sweep->add_option("--vary", so.vary, "KEY=a,b,c or KEY=from:to:count (repeatable; every combination is run)")->required();
  sweep->add_option("--from", so.from, "checkpoint every case starts from (default: the scenario up to "
                                       "coupling.start_time, run once into OUT/base)");
  sweep->add_option("--out", so.out, "campaign folder (rerun the same command to resume)")->capture_default_str();
  sweep->add_option("--jobs", so.jobs, "cases run at a time")->check(CLI::Range(1, 256))->capture_default_str();
  sweep->add_option("--threads", so.threads, "threads per case")->check(CLI::Range(1, 1024))->capture_default_str();
  sweep->add_option("--set", so.overrides, "override section.key=value for every case (repeatable)");
  executor_options(sweep);

  std::string meas_file;
  auto* meas = app.add_subcommand("measurements", "check a measurement file (experiments with measured channels) and "
                                                  "list what it holds; the channels each experiment type has");
  meas->add_option("file", meas_file, "measurement file (TOML; see examples/measurements_seed.toml)")->required();

  LoopCliOptions lo;
  auto loop_common = [&](CLI::App* c, bool model_required) {
    c->add_option("measurements", lo.measurements, "measurement file (TOML, loop/measurements.h, docs/experiments.md)")->required();
    auto* m = c->add_option("--model", lo.model, "model version file (TOML: name, parent, sets; default: the scenarios as they are)");
    if (model_required) m->required();
    c->add_option("--set", lo.sets, "extra section.key=value for every experiment (repeatable)");
    c->add_option("--only", lo.only, "use only these experiments of the file, by name (repeatable, or a,b)")->delimiter(',');
    c->add_option("--out", lo.out, "working folder (runs, reports)");
    c->add_option("--beds", lo.beds, "folder of settled beds shared by every model version (default OUT/beds)");
    c->add_option("--ledger", lo.ledger, "model ledger folder: record this version's errors (diagnose: its proposed model's, from the "
                                  "runs that check it)");
    c->add_option("--jobs", lo.jobs, "runs at a time");
    c->add_option("--threads", lo.threads, "threads per run");
    c->add_flag("--from-beds", lo.from_beds, "variants continue from the model's own settled beds (fast; only for effects "
                                             "that do not change how the soil settles; refused when --beds holds another "
                                             "model's)");
    executor_options(c);
    c->add_flag("--no-scatter", lo.no_scatter, "do not estimate the model's packing scatter (a replicate run per experiment)");
  };
  auto* cmp = app.add_subcommand("compare", "run the model on every experiment of a measurement file: RMSE, NRMSE, bias, chi2, "
                                            "peak error, lag per channel and phase; overlay plots");
  loop_common(cmp, false);
  auto* dia = app.add_subcommand("diagnose", "which effect is missing or which parameter is off: probe runs of every candidate, "
                                             "forward selection against a simulated null, intervals, the misfit that remains");
  loop_common(dia, false);
  dia->add_option("--range", lo.ranges, "searched range of a candidate: EFFECT=0:MAX, EFFECT.PARAM=0:MAX, or a parameter "
                                        "PAIR.PARAM=LO:HI (soil-soil.friction=0.3:0.7, soil.shear_modulus=1e6:1e8)");
  dia->add_option("--candidates", lo.candidates, "only these candidates: effects, mechanism, parameters, or names (sjkr, friction, "
                                                 "\"friction of soil-steel\", soil-steel.friction); default all")->delimiter(',');
  dia->add_option("--alpha", lo.alpha, "false-alarm rate of each selection step (default 0.05)");
  dia->add_option("--max-effects", lo.max_effects, "most candidates forward selection adds (default 3)");
  dia->add_option("--name", lo.name, "name of the model with the best supported effect (default MODEL+EFFECT)");
  dia->add_flag("--no-check", lo.no_check, "do not run the proposed model to check the verdict (it stays a prediction from the "
                                            "probe runs; by default the model is run as dibble compare runs it, and an EXPLAINED "
                                            "its runs reject is withdrawn: NOT CONFIRMED; a NOTHING MISSING is checked by the mean of "
                                            "the model's packings its scatter was made with, and withdrawn when they reject it)");
  auto* rec = app.add_subcommand("recalibrate", "fit parameters of a model to the measurements (3-level factorial or Box-Behnken design, "
                                                "quadratic surface per sample, a verification run)");
  loop_common(rec, true);
  rec->add_option("--fit", lo.fits, "KEY=LOW:HIGH to fit (repeatable: 3^k points for one or two keys, Box-Behnken for more)")->required();
  rec->add_option("--name", lo.name, "name of the recalibrated model (default MODEL-recal)");
  rec->add_option("--replicates", lo.replicates, "packings per design point, their mean fitted (the seed: 3; default 1)")
      ->check(CLI::Range(1, 100));
  rec->add_option("--correct", lo.correct, "up to N runs at the optimum, each shifting the surfaces by their error there "
                                          "(default 0)")
      ->check(CLI::Range(0, 10));
  std::string synth_file;
  uint64_t noise_seed = 1;
  auto* syn = app.add_subcommand("synthesize", "twin experiment: measurements made by a model (e.g. with a hidden effect) on "
                                               "a template's experiments, sample times and uncertainties, plus noise");
  loop_common(syn, true);
  syn->add_option("--write", synth_file, "the measurement file to write")->required();
  syn->add_option("--noise-seed", noise_seed, "seed of the Gaussian noise");
  std::string ledger_dir;
  auto* his = app.add_subcommand("history", "the model versions of a ledger and their errors, as a table and history.png");
  his->add_option("ledger", ledger_dir, "ledger folder")->required();

  CalibrateOptions co;
  auto* cal = app.add_subcommand("calibrate", "designs of experiments, response-surface fits with ANOVA, optimisation");
  cal->require_subcommand(1);
  auto* cdes = cal->add_subcommand("design", "write the runs of a design (coded and actual levels) as CSV");
  cdes->add_option("--factor", co.factors, "KEY=LOW:HIGH (repeatable)")->required();
  cdes->add_option("--type", co.design, "design")
      ->check(CLI::IsMember({"box-behnken", "central-composite", "face-centred", "factorial", "latin-hypercube"}))
      ->capture_default_str();
  cdes->add_option("--centre", co.centre, "centre points")->capture_default_str();
  cdes->add_option("--levels", co.levels, "factorial: levels per factor")->capture_default_str();
  cdes->add_option("--runs", co.runs, "latin-hypercube: runs")->capture_default_str();
  cdes->add_option("--seed", co.seed, "latin-hypercube: seed")->capture_default_str();
  cdes->add_option("--out", co.out, "output directory")->capture_default_str();
  auto* cfit = cal->add_subcommand("fit", "fit a response surface to a CSV of runs: ANOVA, coefficients, diagnostics, optimum");
  cfit->add_option("data", co.data, "CSV with a header row; # lines are comments")->required();
  cfit->add_option("--factor", co.factors, "COLUMN=LOW:HIGH, coded -1 .. +1 (repeatable)")->required();
  cfit->add_option("--response", co.response, "response column")->required();
  cfit->add_option("--model", co.model, "linear, quadratic, seed-cubic, or extra terms on the quadratic: \"A2B,AB2\"")
      ->capture_default_str();
  cfit->add_flag("--snap-levels", co.snap, "round coded values within 0.1 of -1, 0, 1 (levels printed rounded)");
  auto* tgt = cfit->add_option("--target", co.target, "find factor values that give this response");
  cfit->add_flag("--maximise", co.maximise, "find the largest response in the bounds");
  cfit->add_flag("--minimise", co.minimise, "find the smallest response in the bounds");
  cfit->add_option("--out", co.out, "output directory")->capture_default_str();

  // The options every virtual-test verb shares: test parameters, scenario overrides, threads, output.
  const auto test_options = [&co](CLI::App* c, const std::string& params) {
    c->add_option("--param", co.params, "test parameter NAME=VALUE: " + params + " (repeatable)");
    c->add_option("--set", co.overrides, "scenario override, e.g. pairs.soil-steel.rolling_friction=0.2; test.NAME=VALUE is the test "
                                         "parameter NAME (as --param: how a measurement file's conditions set it) (repeatable)");
    c->add_option("--threads", co.threads, "OpenMP threads (per case)")->capture_default_str();
    c->add_option("--out", co.out, "output directory (a campaign's: rerun to resume)")->capture_default_str();
  };
  const std::string repose_params =
      "diameter, height, outlet, gap, radius, fill_time, mass, open_time, settle_max, ke_threshold, slices, seed, psd_file (a TOML file of psd keys: docs/scenarios.md)";
  auto* crep = cal->add_subcommand("repose", "the virtual repose-angle test (funnel over a cylinder chassis): the angle "
                                            "of the heap on 8+ azimuthal slices, PNG of the profile");
  test_options(crep, repose_params);
  crep->add_option("--replicates", co.replicates, "repetitions with packing seeds seed, seed+1, ...")->capture_default_str();
  auto* crun = cal->add_subcommand("run", "run every case of a design CSV as virtual tests (parallel processes, "
                                          "resumable) and gather the responses into OUT/responses.csv and .h5");
  crun->add_option("design", co.data, "design CSV (calibrate design)")->required();
  test_options(crun, repose_params);
  crun->add_option("--replicates", co.replicates, "repetitions per case (the seed: 3)")->capture_default_str();
  crun->add_option("--jobs", co.jobs, "cases at a time")->capture_default_str();
  executor_options(crun);
  crun->add_option("--test", co.test, "virtual test per case: repose (angle) or shear (cohesion, friction angle; "
                                      "--param then takes the shear test's parameters)")
      ->check(CLI::IsMember({"repose", "shear"}))
      ->capture_default_str();
  auto* cver = cal->add_subcommand("verify", "rerun the repose test at the optimum of a fit for a measured angle, with "
                                            "replicates; prediction vs simulation vs measurement");
  cver->add_option("fit", co.data, "folder of a calibrate fit (its fit.csv)")->required();
  cver->add_option("--measured", co.target, "the measured repose angle [deg] (the seed: 36.23)")->required();
  test_options(cver, repose_params);
  cver->add_option("--replicates", co.replicates, "repetitions (the seed: 3)")->capture_default_str();
  auto* cshe = cal->add_subcommand("shear", "the virtual direct-shear test: peak shear stress at each normal stress, "
                                            "the Coulomb fit (cohesion, friction angle), PNG");
  test_options(cshe, "box, lower, upper, gap, radius, fill_height, packing, settle, shear_start, shear_speed, travel, "
                     "rayleigh_fraction, stresses (a,b,..), seed, psd_file (a TOML file of psd keys), lid_speed, "
                     "stiffness_scale (the test soil's G and bond stiffnesses times it, a fixed step over its root)");

  auto* copt = cal->add_subcommand("optimise", "optimise on a stored fit (its fit.csv): a target, the largest or the "
                                              "smallest response inside the factor bounds, multi-start");
  copt->add_option("fit", co.data, "folder of a calibrate fit")->required();
  auto* tgt2 = copt->add_option("--target", co.target, "find factor values that give this response");
  copt->add_flag("--maximise", co.maximise, "the largest response");
  copt->add_flag("--minimise", co.minimise, "the smallest response");

  CLI11_PARSE(app, argc, argv);
  co.has_target = tgt->count() > 0 || tgt2->count() > 0;
  try {
    so.executor = co.executor = lo.executor = executor_spec();
    if (*run) return cmd_run(ro);
    if (*check) return cmd_check(check_file, check_over);
    if (*models) return cmd_models();
    if (*bench) return cmd_bench(bo);
    if (*docs) return cmd_docs(docs_path);
    if (*mexp) {
      if (mo.scenario.empty() == mo.shape.empty()) throw std::invalid_argument("mesh export: give a scenario file or --shape, not both");
      return cmd_mesh_export(mo);
    }
    if (*minfo) return cmd_mesh_info(info_file, info_scale);
    if (*mech) return cmd_mechanism(mo2);
    if (*sweep) return cmd_sweep(so);
    if (*cdes) return cmd_calibrate_design(co);
    if (*cfit) return cmd_calibrate_fit(co);
    if (*crep) return cmd_calibrate_repose(co);
    if (*crun) return cmd_calibrate_run(co);
    if (*cver) return cmd_calibrate_verify(co);
    if (*cshe) return cmd_calibrate_shear(co);
    if (*meas) {
      const auto exps = dibble::loop::load_measurements(meas_file);
      std::cout << meas_file << ": OK, " << exps.size() << " experiment(s)\n";
      for (const auto& x : exps) {
        std::cout << "  " << x.name << " (" << x.type << (x.scenario.empty() ? "" : ", " + x.scenario) << ")";
        for (const auto& c : x.conditions) std::cout << " " << c;
        std::cout << "\n";
        for (const auto& s : x.scalars)
          std::cout << "    " << s.channel << " = " << s.value << " +- " << s.uncertainty << " " << s.unit << "\n";
        for (const auto& s : x.series) {
          std::cout << "    " << s.channel << ": " << s.t.size() << " points, t = " << s.t.front() << " ... " << s.t.back() << " s, +- ";
          if (s.sigma.empty()) std::cout << s.uncertainty;
          else std::cout << *std::min_element(s.sigma.begin(), s.sigma.end()) << " to " << *std::max_element(s.sigma.begin(), s.sigma.end());
          std::cout << " " << s.unit;
          if (!s.repeat.empty())
            std::cout << " white, repeatability " << *std::min_element(s.repeat.begin(), s.repeat.end()) << " to "
                      << *std::max_element(s.repeat.begin(), s.repeat.end()) << " " << s.unit;
          else if (s.repeatability > 0)
            std::cout << " white, repeatability " << s.repeatability << " " << s.unit;
          if (s.correlation_time > 0)
            std::cout << (s.repeat.empty() && s.repeatability == 0 ? ", correlated" : " correlated") << " over " << s.correlation_time << " s";
          std::cout << "\n";
        }
      }
      // The types it uses (built in or declared), with every channel they can be compared on.
      std::vector<std::string> seen;
      for (const auto& x : exps) {
        if (std::find(seen.begin(), seen.end(), x.type) != seen.end()) continue;
        seen.push_back(x.type);
        const auto& t = x.type_of();
        std::cout << "type " << x.type << ": " << t.doc() << (t.has_bed() ? " (settled bed)" : "") << "\n";
        for (const auto& c : t.channels())
          std::cout << "    " << (c.series ? "series " : "scalar ") << c.name << " [" << c.unit << "]" << (c.doc.empty() ? "" : ": " + c.doc) << "\n";
      }
      return 0;
    }
    if (*copt) return cmd_calibrate_optimise(co);
    if (*cmp) return dibble::loop::compare(lo, std::cout);
    if (*dia) return dibble::loop::diagnose(lo, std::cout);
    if (*rec) return dibble::loop::recalibrate(lo, std::cout);
    if (*his) return dibble::loop::history(ledger_dir, std::cout);
    if (*syn) return dibble::loop::synthesize(lo, synth_file, noise_seed, std::cout);
  } catch (const ScenarioError& e) {
    // Each line names its file (a scenario, a measurement file, a library) and line.
    std::cerr << "error in the input:\n" << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    // The scenario checks estimate memory before a run (particles, triangles, checkpoints); what
    // still gets here is an allocation the estimates do not know of.
    std::cerr << "error: out of memory: this command needed more memory than the machine could give "
                 "(fewer particles, a coarser mesh edge or fewer cases at once need less)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
