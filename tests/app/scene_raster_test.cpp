#include "app/scene_raster.h"

#include <gtest/gtest.h>

#include "envs/cursor_env.h"
#include "envs/lunar_lander.h"

namespace mimi {
namespace {

cv::Vec3b pixel(const cv::Mat& image, int x, int y) {
  return image.at<cv::Vec3b>(y, x);
}

TEST(SceneRaster, MapsWorldToPixelsWithYUp) {
  Scene scene;
  scene.world_min = {0, 0};
  scene.world_max = {10, 10};
  scene.background = {0, 0, 0};
  // A red square in the bottom-left quarter of the world.
  scene.add(ScenePolygon{{{0, 0}, {5, 0}, {5, 5}, {0, 5}}, Color{255, 0, 0}, true, {}, 0});
  const cv::Mat image = rasterize_scene(scene, 100, 100);
  EXPECT_EQ(pixel(image, 20, 80), cv::Vec3b(0, 0, 255));  // BGR
  EXPECT_EQ(pixel(image, 80, 20), cv::Vec3b(0, 0, 0));
}

TEST(SceneRaster, KeepsAspectAndCentres) {
  Scene scene;
  scene.world_min = {0, 0};
  scene.world_max = {1, 1};
  scene.background = {9, 9, 9};
  scene.add(ScenePolygon{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}, Color{255, 255, 255}, true, {}, 0});
  const cv::Mat image = rasterize_scene(scene, 200, 100);  // square world in a wide image
  EXPECT_EQ(pixel(image, 100, 50), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(pixel(image, 10, 50), cv::Vec3b(0, 0, 0));  // the letterbox
  EXPECT_EQ(pixel(image, 190, 50), cv::Vec3b(0, 0, 0));
}

// The letterbox is not the scene's background, and nothing is drawn into it.
TEST(SceneRaster, DrawsOnlyInsideTheWorldsRectangle) {
  Scene scene;
  scene.world_min = {0, 0};
  scene.world_max = {1, 1};
  scene.background = {9, 9, 9};
  scene.add(SceneCircle{{1, 0.5f}, 0.3f, Color{0, 255, 0}, true, {}, 0});  // on the right edge
  const cv::Mat image = rasterize_scene(scene, 200, 100);
  EXPECT_EQ(pixel(image, 60, 50), cv::Vec3b(9, 9, 9));
  EXPECT_EQ(pixel(image, 145, 50), cv::Vec3b(0, 255, 0));
  EXPECT_EQ(pixel(image, 155, 50), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(pixel(image, 45, 50), cv::Vec3b(0, 0, 0));
}

TEST(SceneRaster, DrawsCirclesLinesAndText) {
  Scene scene;
  scene.world_max = {100, 100};
  scene.add(SceneCircle{{50, 50}, 10, Color{0, 255, 0}, true, {}, 0});
  scene.add(ScenePolyline{{{0, 90}, {100, 90}}, Color{0, 0, 255}, 2});
  scene.add(SceneText{{5, 30}, "MIMI", Color{255, 255, 255}, 10});
  const cv::Mat image = rasterize_scene(scene, 100, 100);
  EXPECT_EQ(pixel(image, 50, 50), cv::Vec3b(0, 255, 0));
  EXPECT_EQ(pixel(image, 50, 10), cv::Vec3b(255, 0, 0));
  cv::Mat text_area = image(cv::Rect(5, 70, 40, 10));
  EXPECT_GT(cv::countNonZero(text_area.reshape(1)), 20);
}

TEST(SceneRaster, LanderFrameShowsSkyGroundAndLander) {
  LunarLander env(LanderConfig{PadPlacement::kCenter, 500});
  env.reset(0);
  const cv::Mat image = rasterize_scene(env.scene(), 600, 400);
  EXPECT_EQ(pixel(image, 300, 390), cv::Vec3b(210, 205, 205));  // ground
  EXPECT_EQ(pixel(image, 20, 20), cv::Vec3b(30, 14, 12));       // sky
  // The hull is near the top centre, purple.
  const cv::Mat top = image(cv::Rect(250, 0, 100, 60));
  cv::Mat purple;
  cv::inRange(top, cv::Scalar(220, 92, 118), cv::Scalar(240, 112, 138), purple);
  EXPECT_GT(cv::countNonZero(purple), 100);
}

}  // namespace
}  // namespace mimi
