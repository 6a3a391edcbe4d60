// The plots of `motionflow eval`: the flow-field and prediction files they read, the RMS and
// flow-field plots, and running gnuplot (each experiment writes its own plot script).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/demos_csv.hpp"
#include "common/text.hpp"
#include "eval/eval_internal.hpp"
#include "eval/iaal.hpp"
#include "motionflow/gp.hpp"
#include "train/trainer.hpp"

namespace mf::apps::eval_detail {

namespace {

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

}  // namespace

void run_gnuplot(const std::string& script_path, const EvalOptions& opt) {
  // gnuplot opens the PNG itself (following links): refuse what write_file_atomic would refuse.
  if (const std::string err = output_target_error(script_path.substr(0, script_path.size() - 3) + ".png"); !err.empty())
    throw std::runtime_error(err);
  const std::string cmd = "gnuplot '" + script_path + "' 2>&1";
  if (std::system(cmd.c_str()) != 0 && opt.log) opt.log("warning: gnuplot failed on " + script_path);
}

// ---- flow fields and predictions for the plots -------------------------------------------------

// Each cluster's GP mean direction and variance on a grid over the training hand positions.
void write_flow_field(const EvalOptions& opt, const DemoSet& train, const Model<Iaal::Cfg>& model) {
  char line[512];
  AtomicTextFile ff(opt.out + "/flow_field.csv");
  ff << "cluster,x,y,z,vx,vy,vz,var\n";
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo, mean = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const Demo& d : train.demos)
    for (const auto& p : d.h) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      mean += p;
      ++n;
    }
  mean /= static_cast<double>(n);
  const int G = 15;
  std::vector<double> scratch(gp_scratch_size(SbcDouble::kClusterPoints));
  for (int k = 0; k < model.num_clusters; ++k)
    for (int a = 0; a < G; ++a)
      for (int b = 0; b < G; ++b) {
        const double x[3] = {lo.x() + (hi.x() - lo.x()) * a / (G - 1.0), lo.y() + (hi.y() - lo.y()) * b / (G - 1.0), mean.z()};
        double m[3], var;
        gp_predict(model.cluster[k], x, m, &var, scratch.data());
        const double nm = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
        const double s = nm > 0 ? 1.0 / nm : 0.0;
        std::snprintf(line, sizeof line, "%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", k, x[0], x[1], x[2], m[0] * s, m[1] * s,
                      m[2] * s, var);
        ff << line;
      }
  ff.commit();
}

// The kept predictions (plot ratio) of one test demo per label, with its true and human paths.
void write_predictions(const EvalOptions& opt, const DemoSet& test, const Model<Iaal::Cfg>& model, int NT,
                       const std::map<std::size_t, std::map<std::string, Eigen::MatrixXd>>& kept) {
  char line[512];
  AtomicTextFile pp(opt.out + "/predictions.csv");
  pp << "demo,label,cluster_of_label,method,k,x,y,z\n";
  std::map<std::string, bool> shown;
  for (const auto& e : kept) {
    const Demo& d = test.demos[e.first];
    if (shown[d.label] && !d.label.empty()) continue;
    shown[d.label] = true;
    int cl = -1;
    for (int k = 0; k < model.num_clusters; ++k)
      if (d.label == model.cluster_label(k)) cl = k;
    auto put = [&](const std::string& m, const Eigen::MatrixXd& p) {
      for (Eigen::Index k = 0; k < p.rows(); ++k) {
        std::snprintf(line, sizeof line, "%s,%s,%d,%s,%ld,%.6f,%.6f,%.6f\n", csv_field(d.id).c_str(),
                      csv_field(d.label).c_str(), cl, m.c_str(),
                      static_cast<long>(k), p(k, 0), p(k, 1), p(k, 2));
        pp << line;
      }
    };
    put("true_robot", robot_target(d, NT));
    Eigen::MatrixXd hp(static_cast<Eigen::Index>(d.h.size()), 3);
    for (std::size_t k = 0; k < d.h.size(); ++k) hp.row(static_cast<Eigen::Index>(k)) = d.h[k].transpose();
    put("human", hp);
    for (const auto& m : e.second) put(m.first, m.second);
    if (shown.size() >= 4) break;
  }
  pp.commit();
}

// ---- plots (gnuplot) ---------------------------------------------------------------------------

// rms_vs_ratio: per protocol and method, mean and std per ratio (columns 2.. in the order of
// kMainMethods, protocol 1 then 2).
void plot_rms_vs_ratio(const EvalOptions& opt, RmsTable& rms) {
  const std::string& o = opt.out;
  AtomicTextFile dat(o + "/rms_vs_ratio.dat");
  dat << "# ratio";
  for (int pr = 1; pr <= 2; ++pr)
    for (const auto& m : kMainMethods) dat << " p" << pr << "_" << m << "_mean p" << pr << "_" << m << "_std";
  dat << "\n";
  for (double r : opt.ratios) {
    dat << r;
    for (int pr = 1; pr <= 2; ++pr)
      for (const auto& m : kMainMethods) {
        const Stats st = stats(rms[{pr, m}][r]);
        dat << " " << st.mean << " " << st.stddev;
      }
    dat << "\n";
  }
  dat.commit();
  AtomicTextFile gp(o + "/rms_vs_ratio.gp");
  gp << "set terminal pngcairo size 1500,600 noenhanced\nset output '" << o << "/rms_vs_ratio.png'\n"
     << "set multiplot layout 1,2\nset xlabel 'observation ratio'\nset ylabel 'RMS error (m)'\nset key top right\n"
     << "set grid\nset xrange [0.1:1.1]\nset yrange [0:*]\n";
  const char* titles[2] = {"protocol 1: told the duration, whole trajectory",
                           "protocol 2: not told the duration, the rest of the motion"};
  const char* names[4] = {"IAAL (default: conditional prior)", "IAAL (paper)", "IAAL (demo-mean prior)", "MIP"};
  for (int pr = 0; pr < 2; ++pr) {
    gp << "set title '" << titles[pr] << "'\nplot ";
    for (int k = 0; k < 4; ++k) {
      const int col = 2 + 2 * (4 * pr + k);
      gp << (k ? ", " : "") << "'" << o << "/rms_vs_ratio.dat' u ($1+" << 0.01 * (k - 1.5) << "):" << col << ":" << col + 1
         << " w yerrorlines lw 2 t '" << names[k] << "'";
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  gp.commit();
  run_gnuplot(o + "/rms_vs_ratio.gp", opt);
}

void plot_flow_fields(const EvalOptions& opt, const Model<Iaal::Cfg>& model, double plot_ratio) {
  const std::string& o = opt.out;
  AtomicTextFile gp(o + "/flow_fields.gp");
  const int K = model.num_clusters;
  const int cols = K <= 2 ? K : 2, rows = (K + cols - 1) / cols;
  gp << "set terminal pngcairo size " << 700 * cols << "," << 600 * rows << " noenhanced\nset output '" << o
     << "/flow_fields.png'\nset datafile separator ','\nset multiplot layout " << rows << "," << cols
     << " title 'Motion flow models (top-down x-y): GP mean direction (arrows), variance (circles); one test "
        "demo per cluster: human, true robot and predicted robot paths (ratio "
     << plot_ratio << ")'\n";
  for (int k = 0; k < K; ++k) {
    gp << "set title 'cluster " << k << " (" << model.cluster_label(k) << ")'\nset size ratio -1\nset key bottom left font ',8'\n"
       << "plot '" << o << "/flow_field.csv' u ($1==" << k << "?$2:1/0):3:($8*0.02) w circles lc rgb '#cccccc' notitle, "
       << "'' u ($1==" << k << "?$2:1/0):3:($5*0.03):($6*0.03) w vectors lc rgb '#4477aa' notitle";
    for (const std::string m : {"human", "true_robot", "iaal", "iaal_paper", "mip"})
      gp << ", '" << o << "/predictions.csv' u (($3==" << k << ")&&(strcol(4) eq '" << m << "')?$6:1/0):7 w l lw 2 t '" << m << "'";
    gp << "\n";
  }
  gp << "unset multiplot\n";
  gp.commit();
  run_gnuplot(o + "/flow_fields.gp", opt);
}

void write_plots(const EvalOptions& opt, const Model<Iaal::Cfg>& model, RmsTable& rms, int switch_cases) {
  if (!have_gnuplot()) {
    say(opt, "warning: gnuplot not found: plots skipped (CSV files written)");
    return;
  }
  plot_rms_vs_ratio(opt, rms);
  plot_flow_fields(opt, model, opt.ratios[opt.ratios.size() / 2]);
  plot_obstacle(opt);
  if (switch_cases > 0) plot_intention_switch(opt, model, switch_cases);
}

}  // namespace mf::apps::eval_detail
