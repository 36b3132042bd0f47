// src/core/model.c: the model's sizes and bookkeeping (bodies, links,
// coordinates), joint and link names, the floating root's world body, the
// neutral configuration, models side by side, and a model without
// coordinates taken by every algorithm with NULL arrays. Oracles: the sizes
// and names of hand-built models, counted by hand. (Building and welding:
// test_builder.)
#include "jk_test_util.h"

namespace {

TEST(Model, TwoLinkShape) {
  auto m = jkt::make_two_link(jkt::TwoLink());
  EXPECT_EQ(m->nbody, 3);
  EXPECT_EQ(m->nq, 2);
  EXPECT_EQ(m->nv, 2);
  EXPECT_EQ(m->nlink, 3);
  EXPECT_EQ(jk_model_joint(m.get(), "joint2"), 2);
  EXPECT_EQ(jk_model_link(m.get(), "link1"), 1);
  EXPECT_EQ(jk_model_link(m.get(), "nope"), -1);
  EXPECT_EQ(m->dof_parent[0], -1);
  EXPECT_EQ(m->dof_parent[1], 0);
  char buf[64];
  ASSERT_EQ(jk_model_dof_name(m.get(), 1, buf, sizeof buf), JK_OK);
  EXPECT_STREQ(buf, "joint2");
}

TEST(Model, FloatingRootAddsWorldBody) {
  std::mt19937 rng(5);
  auto m = jkt::random_model(rng, 3, 1, true);
  EXPECT_EQ(m->nbody, 5);
  EXPECT_EQ(m->body_link[0], -1);
  EXPECT_EQ(m->body_jnttype[1], JK_JOINT_FLOATING);
  EXPECT_EQ(m->nq, 7 + 3);
  EXPECT_EQ(m->nv, 6 + 3);
  char buf[64];
  ASSERT_EQ(jk_model_q_name(m.get(), 6, buf, sizeof buf), JK_OK);
  EXPECT_STREQ(buf, "j0/qw");
  ASSERT_EQ(jk_model_dof_name(m.get(), 3, buf, sizeof buf), JK_OK);
  EXPECT_STREQ(buf, "j0/vx");
  ASSERT_EQ(jk_model_dof_name(m.get(), 6, buf, sizeof buf), JK_OK);
  EXPECT_STREQ(buf, "j1");
  std::vector<double> q(m->nq, 5.0);
  jk_model_neutral(m.get(), q.data());
  EXPECT_EQ(q[6], 1.0);
  EXPECT_EQ(q[3], 0.0);
}

TEST(Model, TwoModelsCoexist) {
  jkt::TwoLink a, b;
  b.m2 = 10;
  auto ma = jkt::make_two_link(a), mb = jkt::make_two_link(b);
  jkt::Data da(jk_data_create(ma.get())), db(jk_data_create(mb.get()));
  double q[2] = {0.1, 0.2}, ga[2], gb[2];
  ASSERT_EQ(jk_gravity(ma.get(), da.get(), q, ga), JK_OK);
  ASSERT_EQ(jk_gravity(mb.get(), db.get(), q, gb), JK_OK);
  EXPECT_GT(std::fabs(gb[1]), std::fabs(ga[1]));
  double again[2];
  ASSERT_EQ(jk_gravity(ma.get(), da.get(), q, again), JK_OK);
  EXPECT_EQ(again[0], ga[0]);
}

// A model with no coordinates (one link, fixed): the neutral configuration
// is empty, and an empty vector's data() may be NULL (fuzz_urdf found
// memset(NULL, 0, 0), undefined behaviour, under UBSan).
TEST(Model, NoCoordinatesNeutralTakesNull) {
  jk_builder *b = jk_builder_create();
  jk_link_def root = jk_default_link_def();
  root.name = "only";
  root.mass = 1;
  root.inertia[0] = root.inertia[1] = root.inertia[2] = 0.1;
  ASSERT_EQ(jk_builder_add_link(b, &root), 0);
  jkt::Model m(jk_builder_finish(b));
  jk_builder_destroy(b);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->nq, 0);
  jk_model_neutral(m.get(), nullptr);
  // and every algorithm takes its empty arrays as NULL
  jkt::Data d(jk_data_create(m.get()));
  EXPECT_EQ(jk_rnea(m.get(), d.get(), nullptr, nullptr, nullptr, nullptr, nullptr), JK_OK) << d->error;
  EXPECT_EQ(jk_effort_split(m.get(), d.get(), nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr,
                            nullptr, nullptr),
            JK_OK);
  EXPECT_EQ(jk_gravity(m.get(), d.get(), nullptr, nullptr), JK_OK);
  EXPECT_EQ(jk_coriolis(m.get(), d.get(), nullptr, nullptr, nullptr), JK_OK);
  EXPECT_EQ(jk_coriolis_matrix(m.get(), d.get(), nullptr, nullptr, nullptr), JK_OK);
  EXPECT_EQ(jk_aba(m.get(), d.get(), nullptr, nullptr, nullptr, nullptr, nullptr), JK_OK);
  EXPECT_EQ(jk_induced(m.get(), d.get(), nullptr, nullptr, nullptr, 0, nullptr, nullptr, nullptr), JK_OK);
  EXPECT_EQ(jk_rk4(m.get(), d.get(), nullptr, nullptr, nullptr, nullptr, 1e-3, nullptr, nullptr), JK_OK);
}

}  // namespace
