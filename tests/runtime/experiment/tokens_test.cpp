// Observation tokens: the per-step function evaluation uses equals the array functions
// training data goes through, in state and rgb mode; the state token layout; errors named.
#include "tess/experiment/tokens.hpp"

#include <gtest/gtest.h>

#include "policies.hpp"
#include "tess/sim/renderer.hpp"

namespace tess::experiment {
namespace {

// A few steps of a world under a fixed wiggle, observed with or without cameras.
std::vector<sim::Observation> rollout(const sim::SceneSpec& spec, int steps,
                                      sim::Renderer* renderer) {
  sim::World w(spec, 17);
  std::vector<sim::Observation> out;
  for (int t = 0; t < steps; ++t) {
    out.push_back(sim::observe(w, renderer));
    w.step({0.3, -0.2 * (t % 3), -0.4, 0.1, 0, 0.2, t % 2 ? 1.0 : -1.0});
  }
  return out;
}

TEST(Tokens, StateTokensPerStepEqualTheArrayVersion) {
  const sim::SceneSpec spec = sim::default_scene();
  const std::vector<sim::Observation> obs = rollout(spec, 6, nullptr);
  const int dim = static_cast<int>(obs[0].object.size()), entities = 12;
  std::vector<double> object, pos, quat, grip;
  for (const sim::Observation& o : obs) {
    object.insert(object.end(), o.object.begin(), o.object.end());
    pos.insert(pos.end(), o.robot0_eef_pos.begin(), o.robot0_eef_pos.end());
    quat.insert(quat.end(), o.robot0_eef_quat.begin(), o.robot0_eef_quat.end());
    grip.insert(grip.end(), o.robot0_gripper_qpos.begin(), o.robot0_gripper_qpos.end());
  }
  const Eigen::MatrixXf tokens = state_tokens(object.data(), 6, dim, entities);
  const Eigen::MatrixXf proprio = proprio_tokens(pos.data(), quat.data(), grip.data(), 6);
  ASSERT_EQ(tokens.rows(), entities * 7);
  ASSERT_EQ(proprio.rows(), 9);
  const nn::Policy policy = test::random_state_policy(entities, {4, 4, 4}, true, 1);
  for (int t = 0; t < 6; ++t) {
    EXPECT_EQ(observation_tokens(policy, obs[static_cast<std::size_t>(t)]), tokens.col(t))
        << "step " << t;
    EXPECT_EQ(proprio_tokens(obs[static_cast<std::size_t>(t)]), proprio.col(t)) << "step " << t;
  }
  // Layout: object 1's pose, then button 2 as pos, travel, lit, 0, 0 after 8 pose entities.
  const sim::ObjectLayout l = sim::object_layout(spec);
  for (int k = 0; k < 7; ++k)
    EXPECT_EQ(tokens(7 + k, 5), static_cast<float>(obs[5].object[l.object_at(1) + k]));
  for (int k = 0; k < 5; ++k)
    EXPECT_EQ(tokens((8 + 2) * 7 + k, 5), static_cast<float>(obs[5].object[l.button_at(2) + k]));
  EXPECT_EQ(tokens((8 + 2) * 7 + 5, 5), 0.0f);
  EXPECT_EQ(tokens((8 + 2) * 7 + 6, 5), 0.0f);
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(proprio(k, 5), static_cast<float>(obs[5].robot0_eef_pos[k]));
  EXPECT_EQ(proprio(8, 5), static_cast<float>(obs[5].robot0_gripper_qpos[1]));
}

TEST(Tokens, RgbTokensPerStepEqualTheArrayVersion) {
  const sim::SceneSpec spec = sim::default_scene();
  sim::Renderer renderer(84, 84);
  const std::vector<sim::Observation> obs = rollout(spec, 3, &renderer);
  std::vector<std::uint8_t> agentview, eye;
  for (const sim::Observation& o : obs) {
    agentview.insert(agentview.end(), o.agentview_image.data.begin(), o.agentview_image.data.end());
    eye.insert(eye.end(), o.robot0_eye_in_hand_image.data.begin(),
               o.robot0_eye_in_hand_image.data.end());
  }
  nn::EncoderConfig enc;
  enc.seed = 3;
  const nn::Policy policy = test::random_rgb_policy(enc, {4, 4}, 2);
  const Eigen::MatrixXf tokens =
      rgb_tokens(nn::FrozenEncoder(enc), agentview.data(), eye.data(), 3);
  ASSERT_EQ(tokens.rows(), 72 * 64);
  for (int t = 0; t < 3; ++t)
    EXPECT_EQ(observation_tokens(policy, obs[static_cast<std::size_t>(t)]), tokens.col(t))
        << "step " << t;
  EXPECT_NE(tokens.col(0), tokens.col(2));  // the gripper moved
  const std::vector<sim::Observation> blind = rollout(spec, 1, nullptr);
  try {
    observation_tokens(policy, blind[0]);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not rendered"), std::string::npos) << e.what();
  }
}

// A pose-encoder policy reads the encoder's estimates, and with "pose_keypoints" each entity's
// keypoint in both cameras after its estimate; evaluation's per-step tokens equal training's.
TEST(Tokens, PoseTokensCarryEachEntitysKeypointsAfterItsEstimate) {
  const sim::SceneSpec spec = sim::default_scene();
  sim::Renderer renderer(84, 84);
  const std::vector<sim::Observation> obs = rollout(spec, 2, &renderer);
  std::vector<std::uint8_t> agentview, eye;
  for (const sim::Observation& o : obs) {
    agentview.insert(agentview.end(), o.agentview_image.data.begin(), o.agentview_image.data.end());
    eye.insert(eye.end(), o.robot0_eye_in_hand_image.data.begin(),
               o.robot0_eye_in_hand_image.data.end());
  }
  const int entities = 12, F = 16;
  nn::PoseEncoderConfig ec;
  ec.channels = 4, ec.features = F, ec.hidden = 8, ec.targets = entities * 7, ec.seed = 4;
  auto enc = std::make_shared<nn::PoseEncoder>(ec);
  Eigen::MatrixXf points;
  const Eigen::MatrixXf poses = enc->encode({agentview.data(), eye.data()}, 2, &points);
  ASSERT_EQ(points.rows(), 2 * 2 * F);
  EXPECT_EQ(pose_tokens(*enc, agentview.data(), eye.data(), 2, false), poses);
  const Eigen::MatrixXf tokens = pose_tokens(*enc, agentview.data(), eye.data(), 2, true);
  ASSERT_EQ(tokens.rows(), entities * 11);
  for (int t = 0; t < 2; ++t) {
    const int e = 5;  // entity 5: its estimate, then channel 5's x, y in agentview, eye-in-hand
    for (int k = 0; k < 7; ++k) EXPECT_EQ(tokens(e * 11 + k, t), poses(e * 7 + k, t));
    EXPECT_EQ(tokens(e * 11 + 7, t), points(e, t));
    EXPECT_EQ(tokens(e * 11 + 8, t), points(F + e, t));
    EXPECT_EQ(tokens(e * 11 + 9, t), points(2 * F + e, t));
    EXPECT_EQ(tokens(e * 11 + 10, t), points(3 * F + e, t));
  }
  EXPECT_NE(tokens.col(0), tokens.col(1));  // the gripper moved
  // Per step (one frame a forward pass: a batch of two may round its GEMMs differently).
  const std::size_t frame = 84 * 84 * 3;
  for (bool keypoints : {false, true}) {
    nn::Policy policy = test::random_policy(nn::pose_config(entities, {4, 4}, keypoints), true, 2);
    policy.pose_encoder = enc;
    for (int t = 0; t < 2; ++t)
      EXPECT_EQ(
          observation_tokens(policy, obs[static_cast<std::size_t>(t)]),
          pose_tokens(*enc, agentview.data() + t * frame, eye.data() + t * frame, 1, keypoints)
              .col(0))
          << "step " << t << (keypoints ? " with keypoints" : "");
  }
}

TEST(Tokens, BadShapesAndNumbersAreNamed) {
  EXPECT_EQ(state_buttons(7 * 8 + 5 * 4, 12), 4);
  EXPECT_EQ(state_buttons(7 * 4, 4), 0);
  EXPECT_THROW(state_buttons(7 * 8 + 5 * 4, 11), std::invalid_argument);
  EXPECT_THROW(state_buttons(7 * 8 + 5 * 4 + 1, 12), std::invalid_argument);
  std::vector<double> object(14, 0.5);
  object[9] = std::nan("");
  try {
    state_tokens(object.data(), 1, 14, 2);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "state tokens: non-finite value at step 0, index 9");
  }
}

}  // namespace
}  // namespace tess::experiment
