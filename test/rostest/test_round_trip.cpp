// rostest case: the live round trip (rostest_round_trip.test). jk_simulator
// walks leg3 on its treadmill force plate (controller trajectory, contact
// on, 1 kHz, a few strides); joint_kinetics_node (no low-pass, the
// simulator's exact velocities, the plate wrench through the static tf frame
// force_plate) estimates the efforts. Its joint_efforts at each stamp must
// match what the simulator applied (true_efforts) within a tolerance derived
// below, at every compared stamp, and nearly every stamp must be compared.
//
// Which applied effort the estimate corresponds to. The simulator holds
// tau_k over [t_k, t_k+1) (zero-order hold). The node's acceleration at t_k
// is the slope at t_k of the parabola through v_{k-2}, v_{k-1}, v_k:
//   a_k = (1.5 v_k - 2 v_{k-1} + 0.5 v_{k-2}) / h = 1.5 m_{k-1} - 0.5 m_{k-2},
// m_j = (v_{j+1} - v_j) / h the mean acceleration over step j, which the
// dynamics tie to tau_j. Linear in the means, so the node's effort is the
// same extrapolation of the held efforts to t_k:
//   expected_k = 1.5 tau_{k-1} - 0.5 tau_{k-2}.
// It is exact for motion quadratic in time; what remains, per joint i:
// 1. smoothness of the motion: the parabola misses the cubic term,
//    a_k - a(t_k) = -(h^2/3) v''' + ..., weighted by the mass matrix:
//    sum_j |M_ij| |D3 v_j| / (3 h), D3 v = v_k - 3 v_{k-1} + 3 v_{k-2} - v_{k-3}
//    (= h^3 v''');
// 2. smoothness of the non-inertial forces n = C + G - J^T F (Coriolis,
//    gravity, contact; RNEA at zero acceleration): the node uses n at t_k,
//    the held efforts balance n averaged over the steps, and
//    n_k - (1.5 mean_{k-1} n - 0.5 mean_{k-2} n) = (h^2/3) n'' + ...:
//    |D2 n_i| / 3, D2 n = n_k - 2 n_{k-1} + n_{k-2};
// 3. contact modes faster than the step: the ground's friction (slope
//    mu f_n / v_s ~ 6e3 N s/m on a foot of a few kg: ~2e3 1/s) and its
//    spring-damper respond to each effort step within the step, so the
//    wrench sampled at t_k has already answered tau_{k-1}: in the directions
//    the ground carries, the node sees tau_{k-1} instead of 1.5 tau_{k-1} -
//    0.5 tau_{k-2}, off by half the change of the ground's joint-space force
//    over a step. Bounded by 0.5 sum_c |A_ic| max |dW_c| over the last 10
//    steps (dW_c = change of plate wrench component c over one step, A_ic
//    the joint effort i of a unit component c at q_k; the triangle
//    inequality over the components and the window of 10 steps, which
//    covers the relaxation of the slower contact modes, make it an upper
//    bound (measured: the largest error/allowed is 0.74, printed). Signed,
//    0.5 |(A dW)_i| alone is exceeded up to 4x: the response to earlier
//    steps still shows after the rate of the force changes sign).
// The test allows 1.5 times 1 + 2 + 3 (the neglected higher-order terms) plus
// 1e-6 N*m and 1e-9 relative (rounding). Tried offline with slip_velocity
// 0.05 m/s instead of 0.1 (a friction mode twice as stiff): the stance error
// grows to ~0.4 N*m and exceeds this bound at a few stamps in a thousand;
// config/sim_leg3.yaml's 0.1 m/s keeps the mode closer to what 1 kHz
// samples resolve.
//
// Impacts. When a contact point touches down its damper force jumps from 0
// to c d' (no smoothness at all), and when it lifts off the force has a
// kink: the differentiator's three samples then straddle the event, and
// term 3's window sees the jump. Each point's loaded state (d > 0 and
// k d + c d' > 0) is computed here from the true state and the stated
// contact law; stamps from 1 step before to kRelax steps after any point's
// change are excluded (about 4 events x 12 ms per 1.1 s stride, ~4 %) and
// reported: their count and largest error are printed, not checked.
//
// Through a bag (rostest_round_trip_bag.test): the same comparison on
// data/leg3_sim.bag played with `rosbag play --clock` into the node on sim
// time. The bag holds the simulator's messages as published (stamps,
// values), so the expected efforts, the tolerance and the events are the
// same functions of the same data; playback timing can only lose or delay
// messages, which the coverage checks below catch. ~simulator names the
// parameter namespace of the simulator that made the data (default
// /jk_simulator, the live node; for the bag, config/sim_leg3.yaml loaded with
// the bag's duration).
//
// With a moving hip (rostest_round_trip_moving_hip.test: the simulator's
// base_trajectory set, the node's world_frame the simulator's): the hip
// translates in the world along the path's p_b(t), and the simulation runs
// in the hip frame with gravity g - a_b(t) (simulation.h). The same
// comparison, with three changes. The plate is fixed in the world, so its
// origin in the hip frame is p_plate - p_b(t_k) at each step (its axes stay).
// Term 2's non-inertial forces are taken under g - a_b(t_k), since the
// base's acceleration acts on the leg like gravity. And a fourth term: the
// node has no base velocity, it differentiates the hip's sampled position
// twice with the same parabola slope, a_hat_k from p_{k-4} .. p_k, so its
// efforts carry G(q_k; a_b(t_k) - a_hat_k) (the efforts of that "gravity";
// linear): bounded by sum_c |G(q_k; e_c)| |a_hat_k - a_b(t_k)|_c, computed
// from the path's exact positions and acceleration. The base's velocity
// changes no joint effort (a uniform translation). The stamps must start at
// the simulator's step 0 (the hip's first tf position is p_b(0), checked),
// since the path is a function of the simulated time; the node's first 4
// outputs, whose differentiator starts from rest, are not compared.
//
// With an exoskeleton (rostest_round_trip_exo.test, ~exo true): the
// simulator adds the device's efforts to the human's and publishes the parts,
// and the node subtracts the device's (true_device_efforts, same stamps).
// At every compared stamp: true_human + true_device = true_efforts (exactly:
// the simulator's own addition), the device's effort is 0
// or the commanded constant, and biological_efforts against the same
// extrapolation of the human's part less the device's change,
//   1.5 (h + d)_{k-1} - 0.5 (h + d)_{k-2} - d_k,
// within the same tolerance as the total (the device's part is known
// exactly; what the node cannot know is the same as for the total).
#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>

#include "rostest_util.h"
#include "simulation.h"

namespace {

constexpr double kMargin = 1.5;
constexpr int kRelax = 10;  // steps of contact relaxation covered by term 3

double param_double(const std::string &name) {
  double v = 0;
  if (!ros::param::get(name, v)) throw std::runtime_error("the .test must set " + name);
  return v;
}

TEST(RoundTrip, NodeRecoversTheAppliedEfforts) {
  ros::NodeHandle nh;
  // the truth last: a bag player waiting for subscribers starts with it
  tf2_ros::Buffer tf;
  tf2_ros::TransformListener listener(tf);
  jkr::Inbox<sensor_msgs::JointState> efforts(nh, "joint_efforts");
  jkr::Inbox<geometry_msgs::WrenchStamped> plate(nh, "force_plate/wrench");
  jkr::Inbox<sensor_msgs::JointState> truth(nh, "true_efforts");
  const bool exo = ros::param::param<bool>("~exo", false);
  std::unique_ptr<jkr::Inbox<sensor_msgs::JointState>> human, device, bio;
  if (exo) {
    human.reset(new jkr::Inbox<sensor_msgs::JointState>(nh, "true_human_efforts"));
    device.reset(new jkr::Inbox<sensor_msgs::JointState>(nh, "true_device_efforts"));
    bio.reset(new jkr::Inbox<sensor_msgs::JointState>(nh, "biological_efforts"));
  }

  const std::string sim = ros::param::param<std::string>("~simulator", "/jk_simulator");
  const double rate = param_double(sim + "/rate_hz"), duration = param_double(sim + "/duration");
  const double h = 1.0 / rate;
  const long steps = std::lround(duration * rate);
  ASSERT_GT(steps, 1000) << "the simulator needs a duration-limited run of more than 1 s";

  // the model with the node's gravity
  jk::ModelPtr model = jk::model_from_urdf_string(jkr::robot_description());
  std::vector<double> g;
  ASSERT_TRUE(ros::param::get("/joint_kinetics/gravity", g) && g.size() == 3);
  ASSERT_EQ(jk_model_set_gravity(model.get(), g.data()), JK_OK);
  const jk_model *m = model.get();
  jk::DataPtr data(jk_data_create(m));
  jk_data *d = data.get();
  const int n = m->nv;
  std::string link;
  ASSERT_TRUE(ros::param::get(sim + "/contact_link", link));
  const int body = m->link_body[jk::link_index(*m, link)];

  // a moving hip (header): the path, and the frame it moves in
  std::string base_file, world_frame;
  ros::param::param<std::string>(sim + "/base_trajectory", base_file, "");
  std::unique_ptr<jk::sim::Trajectory> base;
  if (!base_file.empty()) {
    base.reset(new jk::sim::Trajectory(jk::sim::Trajectory::load_path(base_file)));
    ASSERT_TRUE(ros::param::get(sim + "/world_frame", world_frame));
  }
  const std::string root = m->link_name[m->body_link[0]];

  // the plate frame, as the simulator broadcasts it (from the hip, or from
  // the world with a moving hip)
  geometry_msgs::TransformStamped T;
  try {
    T = tf.lookupTransform(base ? world_frame : root, "force_plate", ros::Time(0), ros::Duration(20.0));
  } catch (const tf2::TransformException &e) {
    FAIL() << "no static transform to force_plate: " << e.what();
  }
  double R[9], p_plate[3] = {T.transform.translation.x, T.transform.translation.y, T.transform.translation.z};
  {
    const auto &r = T.transform.rotation;
    const tf2::Matrix3x3 M(tf2::Quaternion(r.x, r.y, r.z, r.w));
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) R[3 * i + j] = M[i][j];
  }

  // the whole run: the simulator's last step, then the node's output for it
  ASSERT_TRUE(truth.wait_more_than(0, 30.0)) << "no true_efforts";
  const ros::Time first = truth.messages().front().header.stamp;
  auto index = [&](const ros::Time &t) { return std::lround((t - first).toSec() * rate); };
  // the hip's path at step k (zero without a moving hip); its position
  // sampled as the node sees it, for the differentiator's estimate
  auto base_at = [&](long k, double pb[3], double ab[3]) {
    if (base) {
      base->eval(static_cast<double>(k) * h, pb, nullptr, ab);
      return;
    }
    for (int i = 0; i < 3; i++) pb[i] = ab[i] = 0.0;
  };
  if (base) {
    double pb[3], ab[3];
    base_at(0, pb, ab);
    try {
      const auto hip = tf.lookupTransform(world_frame, root, first, ros::Duration(5.0)).transform.translation;
      EXPECT_NEAR(hip.x, pb[0], 1e-12);
      EXPECT_NEAR(hip.y, pb[1], 1e-12);
      EXPECT_NEAR(hip.z, pb[2], 1e-12);
    } catch (const tf2::TransformException &e) {
      FAIL() << "no " << world_frame << " -> " << root << " at the first stamp: " << e.what();
    }
  }
  // the plate origin in the hip frame at step k
  auto plate_origin = [&](long k, double p[3]) {
    double pb[3], ab[3];
    base_at(k, pb, ab);
    for (int i = 0; i < 3; i++) p[i] = p_plate[i] - pb[i];
  };
  // the start delay has the simulator begin after we subscribed, so its step
  // k is our index k; should we have missed the start anyway, the end is
  // when the stream has stopped for 2 s
  auto at_end = [&](const std::vector<sensor_msgs::JointState> &v) { return index(v.back().header.stamp) >= steps - 1; };
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(duration + 30.0);
  for (size_t had = 0; !truth.wait(at_end, 2.0);) {
    ASSERT_LT(ros::WallTime::now(), give_up) << "the simulator did not run to its end";
    if (truth.size() == had) break;
    had = truth.size();
  }
  const ros::Time last = truth.messages().back().header.stamp;
  ASSERT_GE(efforts.wait_stamp(last, 10.0), 0)
      << "no joint_efforts for the last true_efforts stamp (step " << index(last) << "); "
      << efforts.size() << " joint_efforts received, the last for step "
      << (efforts.size() ? index(efforts.messages().back().header.stamp) : -1);

  // by step index (from the first truth we received)
  std::map<long, sensor_msgs::JointState> tr, est;
  std::map<long, geometry_msgs::WrenchStamped> wr;
  long jitter = 0;  // stamps must be exactly first + k / rate (integer ns)
  for (const auto &x : truth.messages()) {
    const long k = index(x.header.stamp);
    if (x.header.stamp != first + ros::Duration().fromNSec(std::llround(k * 1e9 / rate))) jitter++;
    tr[k] = x;
  }
  EXPECT_EQ(jitter, 0) << "true_efforts stamps off the t0 + k / rate_hz grid";
  EXPECT_EQ(tr.size(), truth.size()) << "one true_efforts message per step";
  for (const auto &x : efforts.messages()) est[index(x.header.stamp)] = x;
  for (const auto &x : plate.messages()) wr[index(x.header.stamp)] = x;
  ASSERT_FALSE(est.empty());
  std::map<long, sensor_msgs::JointState> hum, dev, bio_est;
  if (exo) {
    ASSERT_GE(bio->wait_stamp(last, 10.0), 0) << "no biological_efforts for the last stamp";
    for (const auto &x : human->messages()) hum[index(x.header.stamp)] = x;
    for (const auto &x : device->messages()) dev[index(x.header.stamp)] = x;
    for (const auto &x : bio->messages()) bio_est[index(x.header.stamp)] = x;
  }
  const int knee = jk::joint_dof(*m, "knee_joint"), ankle = jk::joint_dof(*m, "ankle_joint");
  long exo_compared = 0, exo_assisted = 0;
  double exo_max_err = 0;

  auto wrench6 = [&](long k, double w[6]) { jk::wrench_from_msg(wr.at(k).wrench, w); };
  // non-inertial joint forces n(q, v, F) at step k: RNEA at zero acceleration
  auto nonin = [&](long k, double out[]) {
    const auto &s = tr.at(k);
    std::vector<double> fext(6 * m->nbody, 0.0), zero(n, 0.0);
    double w[6], fw[3], nw[3], p[3], pb[3], ab[3], ge[3];
    wrench6(k, w);
    plate_origin(k, p);
    base_at(k, pb, ab);
    for (int i = 0; i < 3; i++) ge[i] = g[i] - ab[i];  // the moving frame's gravity
    EXPECT_EQ(jk_model_set_gravity(model.get(), ge), JK_OK);
    EXPECT_EQ(jk_kinematics(m, d, s.position.data()), JK_OK);
    for (int i = 0; i < 3; i++) {
      fw[i] = R[3 * i] * w[3] + R[3 * i + 1] * w[4] + R[3 * i + 2] * w[5];
      nw[i] = R[3 * i] * w[0] + R[3 * i + 1] * w[1] + R[3 * i + 2] * w[2];
    }
    EXPECT_EQ(jk_wrench_world(m, d, body, fw, p, nw, fext.data() + 6 * body), JK_OK);
    EXPECT_EQ(jk_rnea(m, d, s.position.data(), s.velocity.data(), zero.data(), fext.data(), out), JK_OK);
    EXPECT_EQ(jk_model_set_gravity(model.get(), g.data()), JK_OK);
  };
  // A_ic: joint efforts of a unit plate-wrench component c at q (gravity
  // and motion cancel in the difference)
  auto unit_map = [&](long k, const std::vector<double> &q, std::vector<double> &A) {
    std::vector<double> zero(n, 0.0), base(n), with(n);
    double p[3];
    plate_origin(k, p);
    EXPECT_EQ(jk_kinematics(m, d, q.data()), JK_OK);
    EXPECT_EQ(jk_rnea(m, d, q.data(), zero.data(), zero.data(), nullptr, base.data()), JK_OK);
    for (int c = 0; c < 6; c++) {
      std::vector<double> fext(6 * m->nbody, 0.0);
      double fw[3], nw[3];
      for (int i = 0; i < 3; i++) {
        fw[i] = c >= 3 ? R[3 * i + c - 3] : 0.0;
        nw[i] = c < 3 ? R[3 * i + c] : 0.0;
      }
      EXPECT_EQ(jk_wrench_world(m, d, body, fw, p, nw, fext.data() + 6 * body), JK_OK);
      EXPECT_EQ(jk_rnea(m, d, q.data(), zero.data(), zero.data(), fext.data(), with.data()), JK_OK);
      for (int i = 0; i < n; i++) A[i * 6 + c] = with[i] - base[i];
    }
  };
  // term 4 (header): the efforts of the node's error in the hip's
  // acceleration, bounded component by component
  auto base_term = [&](long k, const std::vector<double> &q, std::vector<double> &bound) {
    if (!base) return;
    double pj[5][3], ab[3], pb[3], vhat[3][3], ahat[3];
    for (int j = 0; j < 5; j++) base_at(k - j, pj[j], ab);  // p_k .. p_{k-4}
    for (int j = 0; j < 3; j++)
      for (int c = 0; c < 3; c++) vhat[j][c] = (1.5 * pj[j][c] - 2 * pj[j + 1][c] + 0.5 * pj[j + 2][c]) / h;
    for (int c = 0; c < 3; c++) ahat[c] = (1.5 * vhat[0][c] - 2 * vhat[1][c] + 0.5 * vhat[2][c]) / h;
    base_at(k, pb, ab);
    std::vector<double> zero(n, 0.0), gc(n);
    for (int c = 0; c < 3; c++) {
      double e[3] = {0, 0, 0};
      e[c] = 1.0;
      EXPECT_EQ(jk_model_set_gravity(model.get(), e), JK_OK);
      EXPECT_EQ(jk_rnea(m, d, q.data(), zero.data(), zero.data(), nullptr, gc.data()), JK_OK);
      for (int i = 0; i < n; i++) bound[i] += std::fabs(gc[i]) * std::fabs(ahat[c] - ab[c]);
    }
    EXPECT_EQ(jk_model_set_gravity(model.get(), g.data()), JK_OK);
  };
  // contact events from the truth and the stated contact law, per point:
  // loaded = penetrating and k d + c d' > 0 (the velocity of the point by
  // central differences of its position along the joint velocities)
  std::vector<std::vector<double>> points;
  {
    XmlRpc::XmlRpcValue v;
    ASSERT_TRUE(ros::param::get(sim + "/contact_points", v));
    for (int i = 0; i < v.size(); i++)
      points.push_back({static_cast<double>(v[i][0]), static_cast<double>(v[i][1]), static_cast<double>(v[i][2])});
  }
  const double k_c = param_double(sim + "/stiffness"), c_c = param_double(sim + "/damping");
  const int contact_link = jk::link_index(*m, link);
  auto point_height = [&](long k, const std::vector<double> &q, const std::vector<double> &pt) {
    double Rl[9], pl[3], p[3];
    plate_origin(k, p);
    EXPECT_EQ(jk_kinematics(m, d, q.data()), JK_OK);
    jk_link_pose(m, d, contact_link, Rl, pl);
    double x[3], h_n = 0;
    for (int i = 0; i < 3; i++) x[i] = Rl[3 * i] * pt[0] + Rl[3 * i + 1] * pt[1] + Rl[3 * i + 2] * pt[2] + pl[i];
    for (int i = 0; i < 3; i++) h_n += (x[i] - p[i]) * R[3 * i + 2];  // along the plate's z = the normal
    return h_n;
  };
  std::map<long, int> loaded;  // bit i: point i loaded
  for (const auto &x : tr) {
    int bits = 0;
    for (size_t i = 0; i < points.size(); i++) {
      const double eps = 1e-6;
      std::vector<double> qp = x.second.position, qm = qp;
      for (int j = 0; j < n; j++) {
        qp[j] += eps * x.second.velocity[j];
        qm[j] -= eps * x.second.velocity[j];
      }
      // the hip's own velocity adds to the point's along the normal
      double vb[3] = {0, 0, 0}, vb_n = 0;
      if (base) base->eval(static_cast<double>(x.first) * h, nullptr, vb, nullptr);
      for (int c = 0; c < 3; c++) vb_n += vb[c] * R[3 * c + 2];
      const double pen = -point_height(x.first, x.second.position, points[i]);
      const double rate_pen =
          -(point_height(x.first, qp, points[i]) - point_height(x.first, qm, points[i])) / (2 * eps) - vb_n;
      if (pen > 0 && k_c * pen + c_c * rate_pen > 0) bits |= 1 << i;
    }
    loaded[x.first] = bits;
  }
  // an event at step j: some point's loaded state differs from step j-1
  auto event = [&](long j) { return loaded.count(j) && loaded.count(j - 1) && loaded[j] != loaded[j - 1]; };

  long compared = 0, excluded = 0, candidates = 0, violations = 0;
  double max_err = 0, max_ratio = 0, impact_err = 0, sum_sq = 0, max_bound = 0, max_stance = 0, max_swing = 0;
  std::string first_violation;
  std::vector<double> A(6 * n), nk(n), nk1(n), nk2(n), nk3(n);
  for (const auto &e : est) {
    const long k = e.first;
    // the node's differentiator saw k-2, k-1, k (each produced an output),
    // and the truth around it is complete
    bool have = est.count(k - 1) && est.count(k - 2) && (!base || k >= 5);
    for (long j = k - kRelax - 1; have && j <= k + 1; j++) have = tr.count(j) && wr.count(j);
    if (!have) continue;
    candidates++;
    bool near_event = false;
    for (long j = k - kRelax; j <= k + 1; j++) near_event = near_event || event(j);
    const auto &s = tr.at(k);
    const auto &out = e.second.effort;
    ASSERT_EQ(e.second.name, s.name) << "joint order";
    std::vector<double> err(n), bio_err;
    bool assisted = false;
    for (int i = 0; i < n; i++)
      err[i] = out[i] - (1.5 * tr.at(k - 1).effort[i] - 0.5 * tr.at(k - 2).effort[i]);
    if (exo && bio_est.count(k) && hum.count(k) && dev.count(k) && dev.count(k - 1) && dev.count(k - 2)) {
      const auto &hk = hum.at(k).effort, &dk = dev.at(k).effort;
      for (int i = 0; i < n; i++) {
        EXPECT_EQ(hk[i] + dk[i], s.effort[i]) << "true parts at step " << k << ", joint " << i;
        const bool driven = i == knee || i == ankle;
        const double commanded = i == knee ? 3.0 : 8.0;
        if (!driven || dk[i] != 0.0) {  // driven: 0 until the first command arrives
          EXPECT_EQ(dk[i], driven ? commanded : 0.0) << "device at step " << k;
        }
        bio_err.push_back(bio_est.at(k).effort[i] -
                          (1.5 * tr.at(k - 1).effort[i] - 0.5 * tr.at(k - 2).effort[i] - dk[i]));
      }
      assisted = dk[ankle] != 0.0;
    }
    if (near_event) {
      excluded++;
      for (int i = 0; i < n; i++) impact_err = std::max(impact_err, std::fabs(err[i]));
      continue;
    }
    // the tolerance (header): terms 1, 2, 3
    EXPECT_EQ(jk_crba(m, d, s.position.data()), JK_OK);
    std::vector<double> M(d->M, d->M + n * n), bound(n, 0.0);
    for (int j = 0; j < n; j++) {
      double d3 = 0;
      for (long c : {k, k + 1}) {
        auto v = [&](long i) { return tr.at(i).velocity[j]; };
        d3 = std::max(d3, std::fabs(v(c) - 3 * v(c - 1) + 3 * v(c - 2) - v(c - 3)));
      }
      for (int i = 0; i < n; i++) bound[i] += std::fabs(M[i * n + j]) * d3 / (3 * h);
    }
    nonin(k + 1, nk1.data());
    nonin(k, nk.data());
    nonin(k - 1, nk2.data());
    nonin(k - 2, nk3.data());
    for (int i = 0; i < n; i++)
      bound[i] += std::max(std::fabs(nk1[i] - 2 * nk[i] + nk2[i]), std::fabs(nk[i] - 2 * nk2[i] + nk3[i])) / 3;
    unit_map(k, s.position, A);
    base_term(k, s.position, bound);
    for (int c = 0; c < 6; c++) {
      double dw = 0, w1[6], w0[6];
      for (long j = k - kRelax + 1; j <= k; j++) {
        wrench6(j, w1);
        wrench6(j - 1, w0);
        dw = std::max(dw, std::fabs(w1[c] - w0[c]));
      }
      for (int i = 0; i < n; i++) bound[i] += 0.5 * std::fabs(A[i * 6 + c]) * dw;
    }
    compared++;
    exo_compared += !bio_err.empty();
    exo_assisted += assisted;
    for (size_t i = 0; i < bio_err.size(); i++) {
      const double allowed = kMargin * bound[i] + 1e-6 + 1e-9 * std::fabs(out[i]);
      exo_max_err = std::max(exo_max_err, std::fabs(bio_err[i]));
      EXPECT_LE(std::fabs(bio_err[i]), allowed) << "biological effort of joint " << i << " at step " << k;
    }
    for (int i = 0; i < n; i++) {
      const double allowed = kMargin * bound[i] + 1e-6 + 1e-9 * std::fabs(out[i]);
      max_err = std::max(max_err, std::fabs(err[i]));
      double &phase = loaded[k] ? max_stance : max_swing;
      phase = std::max(phase, std::fabs(err[i]));
      max_bound = std::max(max_bound, allowed);
      max_ratio = std::max(max_ratio, std::fabs(err[i]) / allowed);
      sum_sq += err[i] * err[i];
      if (std::fabs(err[i]) > allowed && violations++ == 0) {
        std::ostringstream os;
        os << s.name[i] << " at step " << k << ": estimate " << out[i] << " N*m, expected "
           << out[i] - err[i] << " N*m, error " << err[i] << " > allowed " << allowed;
        first_violation = os.str();
      }
    }
  }
  const double rms = std::sqrt(sum_sq / std::max(1L, compared * n));
  std::printf("round trip: %ld stamps compared, %ld excluded at touchdown/lift-off (largest error there %.3g N*m); "
              "error max %.3g N*m (stance %.3g, swing %.3g), rms %.3g N*m, largest allowed %.3g N*m, "
              "max error/allowed %.3f\n",
              compared, excluded, impact_err, max_err, max_stance, max_swing, rms, max_bound, max_ratio);
  if (exo) {
    std::printf("round trip with exoskeleton: %ld stamps compared (%ld assisted), biological error max %.3g N*m\n",
                exo_compared, exo_assisted, exo_max_err);
    EXPECT_GE(exo_compared, static_cast<long>(0.9 * static_cast<double>(compared)));
    EXPECT_GE(exo_assisted, static_cast<long>(0.8 * static_cast<double>(exo_compared)))
        << "the device must be commanded for most of the run";
  }
  RecordProperty("compared", static_cast<int>(compared));
  RecordProperty("max_error_Nm", std::to_string(max_err));
  RecordProperty("rms_error_Nm", std::to_string(rms));
  EXPECT_EQ(violations, 0) << "first: " << first_violation;
  // nearly every stamp: all but the start-up of the node's differentiator
  // and the impact windows (a few per stride)
  EXPECT_GE(candidates, static_cast<long>(0.95 * static_cast<double>(tr.size())))
      << "the node's outputs must cover the run";
  const long strides = std::lround(duration / 1.1);
  EXPECT_LE(excluded, (strides + 1) * 4 * (kRelax + 2)) << "two events per stride for each of two points";
  EXPECT_GE(compared, static_cast<long>(0.9 * static_cast<double>(tr.size())));
}

}  // namespace
