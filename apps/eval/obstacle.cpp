// The obstacle experiment: a sphere at the middle of each target path, the plans with and
// without it (obstacle.csv, its table line and its plot).
#include <algorithm>
#include <cstdio>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/demos_csv.hpp"
#include "common/text.hpp"
#include "eval/eval_internal.hpp"
#include "eval/iaal.hpp"
#include "train/trainer.hpp"

namespace mf::apps::eval_detail {

namespace {

// Arc-length midpoint of a path (rows).
Eigen::Vector3d arc_midpoint(const Eigen::MatrixXd& p) {
  std::vector<double> s(static_cast<std::size_t>(p.rows()), 0.0);
  for (Eigen::Index i = 1; i < p.rows(); ++i)
    s[static_cast<std::size_t>(i)] = s[static_cast<std::size_t>(i - 1)] + (p.row(i) - p.row(i - 1)).norm();
  const double half = 0.5 * s.back();
  for (Eigen::Index i = 1; i < p.rows(); ++i)
    if (s[static_cast<std::size_t>(i)] >= half) {
      const double seg = s[static_cast<std::size_t>(i)] - s[static_cast<std::size_t>(i - 1)];
      const double f = seg > 0 ? (half - s[static_cast<std::size_t>(i - 1)]) / seg : 0.0;
      return ((1 - f) * p.row(i - 1) + f * p.row(i)).transpose();
    }
  return p.row(p.rows() - 1).transpose();
}

}  // namespace

void run_obstacle_experiment(std::ostringstream& table, const EvalOptions& opt, const DemoSet& test, Iaal& iaal,
                             EvalSummary& sum) {
  const int NT = iaal.steps();
  char line[512];
  AtomicTextFile oc(opt.out + "/obstacle.csv");
  oc << "run,demo,label,min_distance_m,clearance_m,rms_free,rms_obstacle,rms_increase,rounds,hand_m,wrist_m,elbow_m,shoulder_m,status,"
        "chosen_sample\n";
  int avoided = 0, held = 0, single = 0;
  double min_d = 1e300, min_c = 1e300, inc = 0;
  const int runs = std::min<int>(opt.obstacle_runs, static_cast<int>(test.demos.size()) > 0 ? opt.obstacle_runs : 0);
  for (int k = 0; k < runs; ++k) {
    const std::size_t i = static_cast<std::size_t>(k) % test.demos.size();
    const Demo& d = test.demos[i];
    const Eigen::MatrixXd target = robot_target(d, NT);
    Obstacle ob;
    ob.center = arc_midpoint(target);
    ob.radius = opt.obstacle_radius;
    const Prefix px = prefix_of(d, 1.0);
    const std::uint64_t seed = seed_for(opt.seed, i, 7.0 + k);
    const IaalPrediction free = iaal.predict(px.t, px.h, d.r.front(), IaalVariant::ours(), seed, d.duration());
    const IaalPrediction p = iaal.predict(px.t, px.h, d.r.front(), IaalVariant::ours(), seed, d.duration(), &ob);
    double per[4];
    for (int a = 0; a < 4; ++a) {
      per[a] = 1e300;
      for (int t = 0; t < NT; ++t)
        per[a] = std::min(per[a], (p.points[static_cast<std::size_t>(a)].row(t).transpose() - ob.center).norm());
    }
    const double ef = path_rms(free.path, target), eo = path_rms(p.path, target);
    std::snprintf(line, sizeof line, "%d,%s,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%.6f,%.6f,%.6f,%.6f,%s,%d\n", k, csv_field(d.id).c_str(),
                  csv_field(d.label).c_str(), p.min_distance, p.min_distance - ob.radius, ef, eo, eo - ef, p.rounds, per[0], per[1],
                  per[2], per[3], status_name(p.status), p.chosen_sample);
    oc << line;
    if (p.status == Status::kObstacleNotCleared) {
      ++held;
    } else {
      avoided += p.min_distance > ob.radius;
      single += p.chosen_sample >= 0;
    }
    min_d = std::min(min_d, p.min_distance);
    min_c = std::min(min_c, p.min_distance - ob.radius);
    inc += eo - ef;
  }
  oc.commit();
  sum.obstacle_runs = runs;
  sum.obstacle_avoided = avoided;
  sum.obstacle_held = held;
  sum.obstacle_min_distance_min = runs ? min_d : 0;
  sum.obstacle_min_clearance_min = runs ? min_c : 0;
  sum.obstacle_rms_increase_mean = runs ? inc / runs : 0;
  std::snprintf(line, sizeof line,
                "\nObstacle experiment (%d runs, sphere of radius %.3f at the middle of the target path, full "
                "observation):\n  %d of %d plans keep hand, wrist, elbow and shoulder outside the sphere (%d of them "
                "the best clearing sample, the weighted plan touching it); %d held the start pose (no sample "
                "cleared it); minimum centre distance over runs %.1f mm (clearance %.1f mm); mean RMS increase %.4f\n",
                runs, opt.obstacle_radius, avoided, runs, single, held, 1000 * sum.obstacle_min_distance_min,
                1000 * sum.obstacle_min_clearance_min, sum.obstacle_rms_increase_mean);
  table << line;
}

void plot_obstacle(const EvalOptions& opt) {
  const std::string& o = opt.out;
  AtomicTextFile gp(o + "/obstacle.gp");
  gp << "set terminal pngcairo size 1200,500 noenhanced\nset output '" << o << "/obstacle.png'\nset datafile separator ','\n"
     << "set multiplot layout 1,2\nset title 'Minimum distance of hand, wrist, elbow, shoulder to the obstacle centre'\n"
     << "set xlabel 'run'\nset ylabel 'mm'\nset style fill solid 0.6\nset grid\n"
     << "plot '" << o << "/obstacle.csv' u 1:($4*1000) every ::1 w boxes t 'min distance', " << 1000 * opt.obstacle_radius
     << " w l lw 2 t 'sphere radius'\n"
     << "set title 'RMS error with and without the obstacle'\nset ylabel 'RMS (m)'\n"
     << "plot '" << o << "/obstacle.csv' u 1:6 every ::1 w lp t 'free', '' u 1:7 every ::1 w lp t 'with obstacle'\n"
     << "unset multiplot\n";
  gp.commit();
  run_gnuplot(o + "/obstacle.gp", opt);
}

}  // namespace mf::apps::eval_detail
