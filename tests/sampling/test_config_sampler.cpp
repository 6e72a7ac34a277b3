// The configuration sampler: the same samples whatever the threads and the block size; the samples are
// exactly the first N collision-free candidates of the streams (recomputed sequentially with the
// kinematics module's own functions); the stored CoMs are those of the stored joints; the reordered,
// lazy collision test is the kinematics predicate; progress goes to the callback only; the CSV; invalid
// options.
#include <gtest/gtest.h>

#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "proxima/kinematics/collision.hpp"
#include "proxima/kinematics/com.hpp"
#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"
#include "proxima/sampling/config_sampler.hpp"

namespace proxima {
namespace {

template <class Model>
ComSamples<double> run(const Model& model, Index n, int threads, Index block, std::uint64_t seed = 3) {
  SamplerOptions o;
  o.samples = n;
  o.seed = seed;
  o.threads = threads;
  o.block = block;
  return sample_com(model, o);
}

template <class Model>
void expect_same_samples_whatever_the_threads(const Model& model) {
  const auto a = run(model, 1500, 1, 64);
  ASSERT_EQ(a.status, SolveStatus::Converged);
  ASSERT_EQ(a.size(), 1500);
  for (int threads : {2, 3}) {
    for (Index block : {Index(7), Index(64)}) {
      const auto b = run(model, 1500, threads, block);
      ASSERT_EQ(b.size(), a.size());
      EXPECT_EQ(b.joints, a.joints) << threads << " threads, block " << block;
      for (int e = 0; e < kNumEndEffectors; ++e) EXPECT_EQ(b.com[std::size_t(e)], a.com[std::size_t(e)]);
      EXPECT_EQ(b.candidates, a.candidates);
      EXPECT_GE(b.evaluated, b.candidates);
    }
  }
  const auto c = run(model, 1500, 2, 64, 4);  // another seed, other samples
  EXPECT_NE(c.joints, a.joints);
}

TEST(ConfigSampler, SameSamplesWhateverTheThreadsTalos) {
  expect_same_samples_whatever_the_threads(robots::talos());
}
TEST(ConfigSampler, SameSamplesWhateverTheThreadsHrp2) {
  expect_same_samples_whatever_the_threads(robots::hrp2());
}

template <class Model>
void expect_first_collision_free_candidates(const Model& model) {
  const Index N = 600;
  const auto s = run(model, N, 2, 32);
  ASSERT_EQ(s.size(), N);
  TreeData<double, typename Model::Structure> data(model);
  typename Model::ConfigVector q = neutral_configuration(model);
  Index n = 0;
  for (Index i = 0; i < s.candidates; ++i) {
    Rng rng(3, std::uint64_t(i));  // candidate i's stream, drawn as random_configuration does
    for (int j = 0; j < Model::nj; ++j)
      q(7 + j) = model.joints[std::size_t(j)].lower +
                 rng.uniform() * (model.joints[std::size_t(j)].upper - model.joints[std::size_t(j)].lower);
    forward_kinematics(model, data, q);
    if (self_collision(model, data)) continue;
    ASSERT_LT(n, N) << "more free candidates than samples before candidate " << i;
    EXPECT_EQ(s.joints.col(n), q.template tail<Model::nj>()) << "sample " << n;
    com_in_end_effectors(model, data, q);
    for (int e = 0; e < kNumEndEffectors; ++e)
      EXPECT_EQ(s.com[std::size_t(e)].col(n), data.com_in_end_effector[std::size_t(e)]);
    ++n;
  }
  EXPECT_EQ(n, N);  // the last candidate counted is the N-th free one
  for (int j = 0; j < Model::nj; ++j) {
    EXPECT_GE(s.joints.row(j).minCoeff(), model.joints[std::size_t(j)].lower);
    EXPECT_LE(s.joints.row(j).maxCoeff(), model.joints[std::size_t(j)].upper);
  }
  EXPECT_NEAR(s.acceptance_rate(), double(N) / double(s.candidates), 1e-15);
  for (int e = 0; e < kNumEndEffectors; ++e)
    EXPECT_EQ(s.frame_names[std::size_t(e)],
              model.frames[std::size_t(model.end_effector_frames[std::size_t(e)])].name);
}

TEST(ConfigSampler, SamplesAreTheFirstFreeCandidatesTalos) {
  expect_first_collision_free_candidates(robots::talos());
}
TEST(ConfigSampler, SamplesAreTheFirstFreeCandidatesHrp2) {
  expect_first_collision_free_candidates(robots::hrp2());
}

template <class Model>
void expect_checker_is_the_kinematics_predicate(const Model& model) {
  TreeData<double, typename Model::Structure> data(model);
  const auto order = detail::pilot_pair_order(model, 5, 300, 0.0);
  ASSERT_EQ(order.size(), model.collision_pairs.size());
  SelfCollisionChecker<Model> reordered(model, order, 0.0), plain(model), with_margin(model, order, 0.02);
  Rng rng(6);
  int colliding = 0;
  for (int t = 0; t < 3000; ++t) {
    const auto q = random_configuration(model, rng);
    forward_kinematics(model, data, q);
    const bool a = reordered.collides(model, data);
    const bool b = plain.collides(model, data);
    const bool m = with_margin.collides(model, data);
    const bool ref = self_collision(model, data);  // updates every capsule
    const bool ref_m = self_collision(model, data, 0.02);
    EXPECT_EQ(a, ref);
    EXPECT_EQ(b, ref);
    EXPECT_EQ(m, ref_m);
    colliding += ref;
  }
  EXPECT_GT(colliding, 0);
  EXPECT_LT(colliding, 3000);
  std::vector<int> bad(model.collision_pairs.size(), 0);
  EXPECT_THROW(SelfCollisionChecker<Model>(model, bad, 0.0), ValueError);
}

TEST(ConfigSampler, ReorderedLazyCheckIsTheKinematicsPredicateTalos) {
  expect_checker_is_the_kinematics_predicate(robots::talos());
}
TEST(ConfigSampler, ReorderedLazyCheckIsTheKinematicsPredicateHrp2) {
  expect_checker_is_the_kinematics_predicate(robots::hrp2());
}

TEST(ConfigSampler, AcceptanceRatesOfTheTwoRobots) {
  // A regression pin, not an independent value: the rates measured once and documented in
  // docs/kinematics.md (~12 % of uniform TALOS configurations and ~64 % of HRP-2's are free). A change
  // of capsules, pairs or limits that moves them must update the docs.
  const auto t = run(robots::talos(), 3000, 2, 64);
  const auto h = run(robots::hrp2(), 3000, 2, 64);
  EXPECT_NEAR(t.acceptance_rate(), 0.12, 0.02);
  EXPECT_NEAR(h.acceptance_rate(), 0.64, 0.03);
}

TEST(ConfigSampler, CapOnCandidatesGivesAPartialResult) {
  SamplerOptions o;
  o.samples = 1000;
  o.max_candidates = 2000;  // ~240 free TALOS configurations
  o.threads = 2;
  const auto s = sample_com(robots::talos(), o);
  EXPECT_EQ(s.status, SolveStatus::IterationLimit);
  EXPECT_GT(s.size(), 100);
  EXPECT_LT(s.size(), 1000);
  EXPECT_EQ(s.candidates, 2000);
  o.collision_margin = 10.0;  // every configuration "collides": nothing accepted, no hang
  const auto none = sample_com(robots::hrp2(), o);
  EXPECT_EQ(none.size(), 0);
  EXPECT_EQ(none.status, SolveStatus::IterationLimit);
}

TEST(ConfigSampler, ProgressGoesToTheCallbackAndNothingIsPrinted) {
  const auto& model = robots::talos();
  const auto plain = run(model, 3000, 2, 64);
  SamplerOptions o;
  o.samples = 3000;
  o.seed = 3;
  o.threads = 2;
  o.progress_interval = 0;  // a call after every block
  std::vector<SamplerProgress> calls;
  o.progress = [&](const SamplerProgress& p) { calls.push_back(p); };  // never two calls at once
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const auto s = sample_com(model, o);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(s.joints, plain.joints);  // the callback changes nothing
  EXPECT_EQ(s.candidates, plain.candidates);
  ASSERT_GE(calls.size(), std::size_t(s.candidates / 64));  // every block reported
  for (std::size_t k = 0; k < calls.size(); ++k) {
    EXPECT_EQ(calls[k].samples, 3000);
    EXPECT_LE(calls[k].accepted, calls[k].evaluated);
    EXPECT_GE(calls[k].seconds, 0.0);
    if (k > 0) {
      EXPECT_GT(calls[k].evaluated, calls[k - 1].evaluated);
      EXPECT_GE(calls[k].accepted, calls[k - 1].accepted);
      EXPECT_GE(calls[k].seconds, calls[k - 1].seconds);
    }
  }
  EXPECT_GE(calls.back().accepted, 3000);
  EXPECT_EQ(calls.back().evaluated, s.evaluated);
  // The default interval: a run of a few milliseconds is not reported.
  o.progress_interval = SamplerOptions().progress_interval;
  calls.clear();
  o.samples = 100;
  sample_com(model, o);
  EXPECT_TRUE(calls.empty());
  // An exception in the callback reaches the caller.
  o.progress_interval = 0;
  o.progress = [](const SamplerProgress&) { throw IoError("progress sink closed"); };
  EXPECT_THROW(sample_com(model, o), IoError);
}

TEST(ConfigSampler, CsvHasTheJointNamesThenTheTwelveCoordinates) {
  const auto& model = robots::hrp2();
  const auto s = run(model, 25, 1, 64);
  const std::string csv = samples_csv(s);
  std::istringstream in(csv);
  std::string header;
  std::getline(in, header);
  std::string expected;
  for (const auto& n : model.joint_names) expected += n + ",";
  expected += "rf_x,rf_y,rf_z,lf_x,lf_y,lf_z,rh_x,rh_y,rh_z,lh_x,lh_y,lh_z";
  EXPECT_EQ(header, expected);
  std::string line;
  Index row = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ls, cell, ',')) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), std::size_t(model.nj + 3 * kNumEndEffectors));
    for (int j = 0; j < model.nj; ++j)
      EXPECT_EQ(v[std::size_t(j)], s.joints(j, row));  // exact: shortest round trip
    for (int e = 0; e < kNumEndEffectors; ++e)
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(v[std::size_t(model.nj + 3 * e + k)], s.com[std::size_t(e)](k, row));
    ++row;
  }
  EXPECT_EQ(row, 25);
  EXPECT_THROW(write_samples_csv("/nonexistent/dir/samples.csv", s), IoError);
}

TEST(ConfigSampler, RejectsInvalidOptions) {
  SamplerOptions o;
  o.samples = 0;
  try {
    sample_com(robots::hrp2(), o);
    ADD_FAILURE() << "no exception";
  } catch (const ValueError& e) {
    EXPECT_NE(std::string(e.what()).find("samples = 0, expected >= 1"), std::string::npos) << e.what();
  }
  o.samples = 10;
  o.collision_margin = -1;
  EXPECT_THROW(sample_com(robots::hrp2(), o), ValueError);
  o.collision_margin = 0;
  o.progress_interval = -1;
  EXPECT_THROW(sample_com(robots::hrp2(), o), ValueError);
  o.progress_interval = SamplerOptions().progress_interval;
  o.block = 0;
  EXPECT_THROW(sample_com(robots::hrp2(), o), ValueError);
  o.block = SamplerOptions().block;
  auto model = robots::hrp2();
  model.joints[2].upper = std::numeric_limits<double>::infinity();
  try {
    sample_com(model, o);
    ADD_FAILURE() << "no exception for an infinite limit";
  } catch (const ValueError& e) {
    EXPECT_NE(std::string(e.what()).find("joint '" + model.joint_names[2] + "' has limits"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace proxima
