// rostest case (rostest_outputs.test): every output topic of the node, as it
// arrives over ROS, with sane content. arm7, one wrench input on the hand
// (in the hand's own frame), publish_induced true, sample_rate_hz 100.
//   1. Stream: a motion quadratic in time at 100 Hz (positions only) with a
//      constant hand wrench at every stamp, until joint_efforts, joint_powers,
//      joint_kinetics, induced_accelerations, kinetics_markers and every
//      reaction_wrenches/<joint> have delivered (provoked: our subscriptions
//      may connect late), then 20 samples more.
//   2. Every message of every topic, for every stamp: finite; names and frames
//      right; power = effort x velocity of the joint_efforts of that stamp;
//      the split sums to the effort; the induced accelerations' columns sum
//      to the acceleration used; one marker per joint, red where the power is
//      positive and blue where it is negative.
//   3. The last stamp (20 samples after any start, so the three-point
//      differentiator is exact for the quadratic motion) against the C core at
//      the analytic state: efforts (jk_rnea), each part of the split (jk_rnea
//      with qd = 0 and/or qdd = 0), reactions (jk_rnea's d->f) in the child
//      link frame. Rounding only: 1e-9 of the largest effort (as test_static).
//   4. /diagnostics and /rosout: a burst of 20 NaN joint states, two stamps
//      with no wrench sample within the input's own max_age (5 ms, in its
//      external_wrenches entry; the node-wide wrench_max_age is 50 ms, and the
//      samples are 10 ms apart), and one gap of three intervals must appear as exactly 20
//      non-finite (and as many more rejected messages than zero-stamp ones,
//      sent to bring up our /rosout link), 2 stale samples of hand_wrench and
//      2 dropped joint states, beside positive input rates and compute times;
//      the burst is warned about, but fewer than 20 times (throttled).
//      (wrench_wait 0.1 s: a joint state waits for the wrench sent just before
//      it on the other connection.)
//   The same case runs against joint_kinetics/KineticsNodelet in a nodelet
//   manager (rostest_nodelet.test): its warnings come from the manager's
//   process, named by ~log_source.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <joint_kinetics/InducedAccelerations.h>
#include <joint_kinetics/JointKinetics.h>
#include <joint_kinetics/JointPowers.h>
#include <rosgraph_msgs/Log.h>
#include <visualization_msgs/MarkerArray.h>

#include "rostest_util.h"

namespace {

using Diag = diagnostic_msgs::DiagnosticArray;
constexpr double kRel = 1e-9, kStep = 0.01;
constexpr int kMore = 20;
const double kN[3] = {0.4, -0.2, 0.3}, kF[3] = {6.0, -4.0, 15.0};

template <class M>
const M *at_stamp(const std::vector<M> &v, const ros::Time &t) {
  for (const M &m : v)
    if (m.header.stamp == t) return &m;
  return nullptr;
}

bool all_finite(const std::vector<double> &v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

double value(const diagnostic_msgs::DiagnosticStatus &s, const std::string &key) {
  const std::string v = jkr::status_value(s, key);
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : std::atof(v.c_str());
}

class Outputs : public ::testing::Test {
 protected:
  Outputs()
      : powers(rig.nh, "joint_powers"), kinetics(rig.nh, "joint_kinetics"),
        induced(rig.nh, "induced_accelerations"), markers(rig.nh, "kinetics_markers"),
        diag(rig.nh, "/diagnostics"), rosout(rig.nh, "/rosout"), wrench_out(rig.nh, "hand_wrench"), hand(rig.ref.link("hand")) {
    for (const std::string &j : rig.ref.joints())
      reactions.emplace_back(new jkr::Inbox<geometry_msgs::WrenchStamped>(rig.nh, "reaction_wrenches/" + j));
  }

  void motion(const ros::Time &t, std::vector<double> &q, std::vector<double> &qd, std::vector<double> &qdd) const {
    const double s = (t - t0).toSec();
    const std::vector<double> c = jkr::fixed_random(17, rig.ref.nv(), 1.0);
    for (int j = 0; j < rig.ref.nv(); j++) {
      const double a = (j % 2 ? -0.6 : 0.8) + 0.1 * j, b = j % 3 ? 0.9 : -1.2;
      q[j] = c[j] + a * s + b * s * s;
      qd[j] = a + 2 * b * s;
      qdd[j] = 2 * b;
    }
  }
  // one sample at t: the wrench (unless without_wrench), then the joint state
  void send(const ros::Time &t, bool without_wrench = false) {
    if (!without_wrench) wrench_out.publish(jkr::wrench("hand", t, kN, kF));
    std::vector<double> q(rig.ref.nv()), qd(q), qdd(q);
    motion(t, q, qd, qdd);
    rig.states.publish(jkr::joint_state(rig.ref.joints(), q, {}, t));
  }
  template <class M>
  bool provoke(jkr::Inbox<M> &in) {
    return jkr::send_until(in, 1, [&] { send(rig.next_stamp(kStep)); }, 20.0);
  }

  jkr::Rig rig;
  ros::Time t0 = rig.next_stamp(0.0);
  jkr::Inbox<joint_kinetics::JointPowers> powers;
  jkr::Inbox<joint_kinetics::JointKinetics> kinetics;
  jkr::Inbox<joint_kinetics::InducedAccelerations> induced;
  jkr::Inbox<visualization_msgs::MarkerArray> markers;
  std::vector<std::unique_ptr<jkr::Inbox<geometry_msgs::WrenchStamped>>> reactions;
  jkr::Inbox<Diag> diag;
  jkr::Inbox<rosgraph_msgs::Log> rosout;
  jkr::Outbox<geometry_msgs::WrenchStamped> wrench_out;
  int hand;
};

TEST_F(Outputs, EveryTopicPublishedWithSaneContent) {
  const jkr::Reference &ref = rig.ref;
  const jk_model *m = ref.model();
  const int n = ref.nv();
  bool induced_on = false;
  ASSERT_TRUE(ros::param::get("/joint_kinetics/publish_induced", induced_on) && induced_on)
      << "the .test sets publish_induced";
  ASSERT_TRUE(rig.connect(20.0)) << "the node did not subscribe to joint_states";
  ASSERT_TRUE(wrench_out.wait_subscriber(20.0)) << "the node did not subscribe to hand_wrench";

  // 1. stream until every topic has delivered, then kMore samples
  ASSERT_TRUE(provoke(rig.efforts)) << "no joint_efforts";
  ASSERT_TRUE(provoke(powers)) << "no joint_powers";
  ASSERT_TRUE(provoke(kinetics)) << "no joint_kinetics";
  ASSERT_TRUE(provoke(induced)) << "no induced_accelerations";
  ASSERT_TRUE(provoke(markers)) << "no kinetics_markers";
  for (size_t j = 0; j < reactions.size(); j++)
    ASSERT_TRUE(provoke(*reactions[j])) << "no reaction_wrenches/" << ref.joints()[j];
  ros::WallRate rate(1.0 / kStep);
  ros::Time last;
  for (int i = 0; i < kMore; i++) {
    send(last = rig.next_stamp(kStep));
    rate.sleep();
  }
  ASSERT_GE(rig.efforts.wait_stamp(last, 10.0), 0) << "no joint_efforts for the last sample";
  ASSERT_GE(powers.wait_stamp(last, 5.0), 0);
  ASSERT_GE(kinetics.wait_stamp(last, 5.0), 0);
  ASSERT_GE(induced.wait_stamp(last, 5.0), 0);
  for (auto &r : reactions) ASSERT_GE(r->wait_stamp(last, 5.0), 0);
  // a MarkerArray has no header: its markers carry the stamp
  ASSERT_TRUE(markers.wait(
      [&](const std::vector<visualization_msgs::MarkerArray> &v) {
        return !v.empty() && !v.back().markers.empty() && v.back().markers[0].header.stamp == last;
      },
      5.0));

  // 2. every message: finite, consistent with the efforts of its stamp. Our
  // subscriptions connected at different times: compared from the first
  // stamp every topic has (from then on none misses one: one connection each)
  const std::vector<sensor_msgs::JointState> eff = rig.efforts.messages();
  ros::Time common = std::max({eff.front().header.stamp, powers.messages().front().header.stamp,
                               kinetics.messages().front().header.stamp, induced.messages().front().header.stamp,
                               markers.messages().front().markers.at(0).header.stamp});
  for (auto &r : reactions) common = std::max(common, r->messages().front().header.stamp);
  ASSERT_LT(common, last);
  for (const auto &e : eff) EXPECT_TRUE(jkr::finite(e));
  long checked = 0;
  for (const auto &pw : powers.messages()) {
    if (pw.header.stamp < common) continue;
    const sensor_msgs::JointState *e = at_stamp(eff, pw.header.stamp);
    ASSERT_TRUE(e) << "joint_powers stamped " << pw.header.stamp << " without joint_efforts";
    ASSERT_EQ(pw.name, ref.joints());
    ASSERT_EQ(pw.power.size(), static_cast<size_t>(n));
    EXPECT_TRUE(all_finite(pw.power));
    for (int j = 0; j < n; j++) EXPECT_EQ(pw.power[j], e->effort[j] * e->velocity[j]) << ref.joints()[j];
    checked++;
  }
  for (const auto &k : kinetics.messages()) {
    if (k.header.stamp < common) continue;
    const sensor_msgs::JointState *e = at_stamp(eff, k.header.stamp);
    ASSERT_TRUE(e) << "joint_kinetics stamped " << k.header.stamp << " without joint_efforts";
    ASSERT_EQ(k.name, ref.joints());
    for (const auto *v : {&k.position, &k.velocity, &k.acceleration, &k.effort, &k.effort_inertial,
                          &k.effort_velocity, &k.effort_gravity, &k.effort_external, &k.power}) {
      ASSERT_EQ(v->size(), static_cast<size_t>(n));
      EXPECT_TRUE(all_finite(*v));
    }
    double scale = 1;
    for (double x : k.effort) scale = std::max(scale, std::fabs(x));
    for (int j = 0; j < n; j++) {
      EXPECT_EQ(k.effort[j], e->effort[j]);
      EXPECT_EQ(k.velocity[j], e->velocity[j]);
      EXPECT_EQ(k.power[j], k.effort[j] * k.velocity[j]);
      EXPECT_NEAR(k.effort_inertial[j] + k.effort_velocity[j] + k.effort_gravity[j] + k.effort_external[j],
                  k.effort[j], kRel * scale)
          << ref.joints()[j];
    }
  }
  const std::vector<joint_kinetics::JointKinetics> kin = kinetics.messages();
  for (const auto &ia : induced.messages()) {
    if (ia.header.stamp < common) continue;
    const joint_kinetics::JointKinetics *k = at_stamp(kin, ia.header.stamp);
    ASSERT_TRUE(k) << "induced_accelerations stamped " << ia.header.stamp << " without joint_kinetics";
    ASSERT_EQ(ia.name, ref.joints());
    const size_t ns = ia.source.size();
    ASSERT_EQ(ns, static_cast<size_t>(n + 3));
    EXPECT_EQ(ia.source[n], "gravity");
    EXPECT_EQ(ia.source[n + 1], "velocity");
    EXPECT_EQ(ia.source[n + 2], "wrench:hand_wrench");
    ASSERT_EQ(ia.acceleration.size(), n * ns);
    ASSERT_TRUE(all_finite(ia.acceleration));
    double biggest = 1;
    for (double x : ia.acceleration) biggest = std::max(biggest, std::fabs(x));
    for (int i = 0; i < n; i++) {
      double sum = 0;
      for (size_t s = 0; s < ns; s++) sum += ia.acceleration[i * ns + s];
      // rounding of M^-1 on the terms (test_kinetics_pipeline: 1e-9 of the largest)
      EXPECT_NEAR(sum, k->acceleration[i], kRel * biggest) << ref.joints()[i] << " at " << ia.header.stamp;
    }
  }
  const std::vector<joint_kinetics::JointPowers> pws = powers.messages();
  int generating = 0, absorbing = 0;
  for (const auto &ma : markers.messages()) {
    ASSERT_EQ(ma.markers.size(), static_cast<size_t>(n));
    if (ma.markers[0].header.stamp < common) continue;
    const joint_kinetics::JointPowers *pw = at_stamp(pws, ma.markers[0].header.stamp);
    ASSERT_TRUE(pw) << "markers stamped " << ma.markers[0].header.stamp << " without joint_powers";
    for (int j = 0; j < n; j++) {
      const visualization_msgs::Marker &mk = ma.markers[j];
      EXPECT_EQ(mk.header.frame_id, m->link_name[m->body_link[m->dof_body[j]]]);
      EXPECT_EQ(mk.header.stamp, pw->header.stamp);
      EXPECT_EQ(mk.type, visualization_msgs::Marker::ARROW);
      ASSERT_EQ(mk.points.size(), 2u);
      EXPECT_TRUE(std::isfinite(mk.points[1].x) && std::isfinite(mk.points[1].y) && std::isfinite(mk.points[1].z));
      if (pw->power[j] > 0) {
        generating++;
        EXPECT_TRUE(mk.color.r == 1.0f && mk.color.b == 0.0f) << ref.joints()[j] << ": generation not red";
      } else if (pw->power[j] < 0) {
        absorbing++;
        EXPECT_TRUE(mk.color.r == 0.0f && mk.color.b == 1.0f) << ref.joints()[j] << ": absorption not blue";
      }
    }
  }
  EXPECT_GT(generating, 0) << "the motion must generate and absorb power for the colours to be tested";
  EXPECT_GT(absorbing, 0);
  for (int j = 0; j < n; j++)
    for (const auto &r : reactions[j]->messages()) {
      EXPECT_EQ(r.header.frame_id, m->link_name[m->body_link[m->dof_body[j]]]) << ref.joints()[j];
      const auto &w = r.wrench;
      EXPECT_TRUE(std::isfinite(w.torque.x + w.torque.y + w.torque.z + w.force.x + w.force.y + w.force.z));
    }
  EXPECT_GE(checked, kMore);  // from common on: at least the kMore streamed last

  // 3. the last stamp against the core
  std::vector<double> q(n), qd(n), qdd(n);
  motion(last, q, qd, qdd);
  double R[9], p[3];
  ref.link_pose(q, hand, R, p);
  std::vector<double> fext = ref.no_wrench();
  ref.add_wrench(hand, R, p, kN, kF, fext);
  const std::vector<double> zero(n, 0.0);
  const std::vector<double> G = ref.efforts(q, zero, zero), V = ref.efforts(q, qd, zero),
                            I = ref.efforts(q, zero, qdd), E = ref.efforts(q, zero, zero, fext);
  const std::vector<double> tau = ref.efforts(q, qd, qdd, fext);  // last: d->f are its reactions
  const jk_data *d = ref.data();
  double scale = 1;
  for (double x : tau) scale = std::max(scale, std::fabs(x));
  const sensor_msgs::JointState *e = at_stamp(eff, last);
  const joint_kinetics::JointKinetics *k = at_stamp(kin, last);
  ASSERT_TRUE(e && k);
  jkr::expect_efforts(*e, ref, tau, kRel, "last sample");
  for (int j = 0; j < n; j++) {
    const std::string &J = ref.joints()[j];
    // the differentiator's rounding: ulps of q (~5) over 10 ms, ~1e-13, then
    // over 10 ms again, ~1e-10; times M (~1) in the inertial part and reactions
    EXPECT_NEAR(k->velocity[j], qd[j], 1e-9) << J;
    EXPECT_NEAR(k->acceleration[j], qdd[j], 1e-8) << J;
    EXPECT_NEAR(k->effort_gravity[j], G[j], kRel * scale) << J;
    EXPECT_NEAR(k->effort_velocity[j], V[j] - G[j], kRel * scale) << J;
    EXPECT_NEAR(k->effort_inertial[j], I[j] - G[j], 1e-8 * scale) << J;
    EXPECT_NEAR(k->effort_external[j], E[j] - G[j], kRel * scale) << J;
    const std::vector<geometry_msgs::WrenchStamped> rs = reactions[j]->messages();
    const geometry_msgs::WrenchStamped *r = at_stamp(rs, last);
    ASSERT_TRUE(r);
    double got[6];
    jk::wrench_from_msg(r->wrench, got);
    const int b = m->dof_body[j];
    for (int c = 0; c < 6; c++) EXPECT_NEAR(got[c], d->f[6 * b + c], 1e-8 * scale) << J << " reaction " << c;
  }

  // 4. diagnostics and throttled warnings. Our /rosout link may come up after
  // the node's first warnings: a zero-stamped joint state is sent every 1.2 s
  // (the throttle: one warning per kind and second) until its warning comes.
  // the process the node's warnings come from: the node, or the nodelet's
  // manager (~log_source)
  const std::string source = ros::NodeHandle("~").param<std::string>("log_source", "/joint_kinetics");
  auto warnings = [&source](const std::vector<rosgraph_msgs::Log> &v, const std::string &text) {
    long c = 0;
    for (const auto &l : v)
      c += l.name == source && l.level == rosgraph_msgs::Log::WARN && l.msg.find(text) != std::string::npos;
    return c;
  };
  bool linked = false;
  for (int i = 0; i < 12 && !linked; i++) {
    rig.states.publish(jkr::joint_state(ref.joints(), q, {}, ros::Time()));
    linked = rosout.wait([&](const std::vector<rosgraph_msgs::Log> &v) { return warnings(v, "stamp is 0") > 0; }, 1.2);
  }
  ASSERT_TRUE(linked) << "no 'stamp is 0' warning on /rosout";
  // a burst of kBurst NaN joint states (all stamped like the good sample after
  // them, which must still be used): each rejected, warned about at least once
  // and, throttled, fewer than kBurst times
  constexpr int kBurst = 20;
  const ros::Time nan_stamp = rig.next_stamp(kStep);
  for (int i = 0; i < kBurst; i++) {
    std::vector<double> bad(n, 0.0);
    bad[i % n] = std::numeric_limits<double>::quiet_NaN();
    rig.states.publish(jkr::joint_state(ref.joints(), bad, {}, nan_stamp));
  }
  send(nan_stamp);  // the stamp the rejected ones did not take
  rate.sleep();
  for (int i = 0; i < 2; i++) {
    send(rig.next_stamp(kStep), true);
    rate.sleep();
  }
  rig.next_stamp(2 * kStep);  // two samples missing
  auto counted = [&](const std::vector<Diag> &v) {
    for (const Diag &a : v) {
      const diagnostic_msgs::DiagnosticStatus *s = jkr::kinetics_status(a);
      if (s && value(*s, "count: non-finite value") == kBurst &&
          value(*s, "rejected messages (total)") == kBurst + value(*s, "count: zero stamp") &&
          value(*s, "hand_wrench stale samples (total)") == 2 && value(*s, "dropped joint states (total)") == 2)
        return true;
    }
    return false;
  };
  bool got = false;
  for (int i = 0; i < 1000 && !got; i++) {  // up to 10 s of samples, each waiting 10 ms for the report
    send(rig.next_stamp(kStep));
    got = diag.wait(counted, kStep);
  }
  ASSERT_TRUE(got) << "no /diagnostics with " << kBurst << " non-finite, 2 stale and 2 dropped";
  EXPECT_TRUE(rosout.wait([&](const std::vector<rosgraph_msgs::Log> &v) { return warnings(v, "is nan") > 0; }, 5.0))
      << "no warning for the NaN joint states";
  EXPECT_LT(warnings(rosout.messages(), "is nan"), kBurst) << "warnings not throttled";
  bool rates = false;
  for (const Diag &a : diag.messages()) {
    const diagnostic_msgs::DiagnosticStatus *s = jkr::kinetics_status(a);
    if (!s) continue;
    for (const char *key : {"joint_states rate (Hz)", "hand_wrench rate (Hz)", "output rate (Hz)",
                            "outputs (total)", "dropped joint states (total)", "rejected messages (total)",
                            "hand_wrench stale samples (total)", "compute time mean (us)", "compute time max (us)",
                            "sample interval (s)", "filter delay (s)", "joint_states received (total)",
                            "hand_wrench received (total)", "hand_wrench lost samples (total)",
                            "lost joint states (total)"})
      EXPECT_TRUE(std::isfinite(value(*s, key)) && value(*s, key) >= 0) << "/diagnostics key '" << key << "'";
    EXPECT_EQ(value(*s, "sample interval (s)"), kStep);
    EXPECT_EQ(value(*s, "filter delay (s)"), 0.0);
    EXPECT_GE(value(*s, "compute time max (us)"), value(*s, "compute time mean (us)"));
    // the histogram counts every output since the start: "<=5: n, ..., >1000: n"
    const std::string hist = jkr::status_value(*s, "compute time histogram (us, total)");
    long counted = 0, bins = 0;
    for (size_t at = hist.find(": "); at != std::string::npos; at = hist.find(": ", at + 2), bins++)
      counted += std::atol(hist.c_str() + at + 2);
    EXPECT_EQ(bins, 9) << hist;
    EXPECT_EQ(counted, static_cast<long>(value(*s, "outputs (total)"))) << hist;
    rates = rates || (value(*s, "joint_states rate (Hz)") > 0 && value(*s, "hand_wrench rate (Hz)") > 0 &&
                      value(*s, "output rate (Hz)") > 0 && value(*s, "compute time mean (us)") > 0);
  }
  EXPECT_TRUE(rates) << "no report with positive input and output rates and compute time";
  const std::vector<Diag> reports = diag.messages();
  const diagnostic_msgs::DiagnosticStatus *s = nullptr;
  for (const Diag &a : reports)
    if (jkr::kinetics_status(a) && counted({a})) s = jkr::kinetics_status(a);
  ASSERT_TRUE(s);
  EXPECT_EQ(jkr::status_value(*s, "watchdog"), "ok");
  EXPECT_EQ(value(*s, "count: stale wrench"), 2);
  EXPECT_GE(value(*s, "outputs (total)"), static_cast<double>(eff.size()));
}

}  // namespace
