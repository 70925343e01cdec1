#include "client/cli/sequence_messages.h"

#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <ulysse/client.h>

#include "core/base/error.h"

namespace ulysse::cli {
namespace {

void ToVec2(const Vector2& v, v1::Vec2* out) {
  out->set_x(v.x());
  out->set_y(v.y());
}

v1::Correspondences FromCorrespondenceList(const std::vector<Correspondence>& list) {
  v1::Correspondences out;
  for (const Correspondence& c : list) {
    auto* item = out.add_items();
    item->set_point_i(c.point_i);
    item->set_point_j(c.point_j);
    ToVec2(c.s1, item->mutable_s1());
    ToVec2(c.s2, item->mutable_s2());
  }
  return out;
}

std::optional<Rigid3> At(const std::vector<StampedPose>& poses, double t) {
  const StampedPose* p = FindNearestPose(poses, t);
  return p ? std::optional<Rigid3>(p->pose) : std::nullopt;
}

}  // namespace

v1::Pose ToPose(const Rigid3& r) {
  v1::Pose p;
  p.mutable_translation()->set_x(r.translation.x());
  p.mutable_translation()->set_y(r.translation.y());
  p.mutable_translation()->set_z(r.translation.z());
  p.mutable_rotation()->set_x(r.rotation.x());
  p.mutable_rotation()->set_y(r.rotation.y());
  p.mutable_rotation()->set_z(r.rotation.z());
  p.mutable_rotation()->set_w(r.rotation.w());
  return p;
}

Rigid3 ToRigid(const v1::Pose& p) {
  return Rigid3(Eigen::Quaterniond(p.rotation().w(), p.rotation().x(), p.rotation().y(), p.rotation().z()),
                Vector3(p.translation().x(), p.translation().y(), p.translation().z()));
}

v1::Correspondences CorrespondencesFromFile(const std::string& path) {
  return FromCorrespondenceList(ReadCorrespondences(path));
}

InitialPoseSource ParseInitialPoseSource(const std::string& text, const std::string& flag) {
  if (text == "auto") return InitialPoseSource::kAuto;
  if (text == "pose") return InitialPoseSource::kPose;
  if (text == "correspondences") return InitialPoseSource::kCorrespondences;
  if (text == "global") return InitialPoseSource::kGlobal;
  throw Error(flag + " must be auto, pose, correspondences or global, got '" + text + "'");
}

v1::CreateSessionRequest SessionRequestFromSequence(const Sequence& seq, const std::string& session_id,
                                                    const std::string& model_id, InitialPoseSource source) {
  v1::CreateSessionRequest r;
  r.set_session_id(session_id);
  r.set_model_id(model_id);
  auto* c = r.mutable_camera();
  c->set_width(seq.camera.width);
  c->set_height(seq.camera.height);
  c->set_fx(seq.camera.fx);
  c->set_fy(seq.camera.fy);
  c->set_cx(seq.camera.cx);
  c->set_cy(seq.camera.cy);
  if (seq.camera.HasDistortion()) {
    for (double d : seq.camera.distortion) c->add_distortion(d);
  }
  auto* m = r.mutable_motion();
  m->set_model(seq.motion == MotionModel::kFree ? v1::MOTION_MODEL_FREE : v1::MOTION_MODEL_PLANAR);
  m->mutable_up()->set_x(seq.up.x());
  m->mutable_up()->set_y(seq.up.y());
  m->mutable_up()->set_z(seq.up.z());
  if (seq.robot_from_cam) *m->mutable_robot_from_cam() = ToPose(*seq.robot_from_cam);
  if (source == InitialPoseSource::kGlobal) return r;  // no pose: the session localizes itself
  const bool has_pose = seq.initial_world_from_cam.has_value();
  const bool has_correspondences = !seq.initial_correspondences.empty();
  if (source == InitialPoseSource::kPose && !has_pose) {
    throw Error(seq.directory.string() + ": the first pose should come from the manifest's initial_pose, but it has none");
  }
  if (source == InitialPoseSource::kCorrespondences && !has_correspondences) {
    throw Error(seq.directory.string() +
                ": the first pose should come from initial correspondences, but the sequence has none");
  }
  if (has_pose && source != InitialPoseSource::kCorrespondences) {
    *r.mutable_initial_world_from_cam() = ToPose(*seq.initial_world_from_cam);
  } else if (has_correspondences) {
    *r.mutable_initial_correspondences() = FromCorrespondenceList(seq.initial_correspondences);
  } else {
    throw Error(seq.directory.string() +
                ": the sequence has neither an initial pose nor initial correspondences (try --init global)");
  }
  return r;
}

std::vector<v1::Image> LoadFrameImages(const Sequence& seq, FrameImageMode mode) {
  std::vector<v1::Image> out;
  out.reserve(seq.frames.size());
  for (const FrameRef& f : seq.frames) {
    v1::Image image;
    if (mode == FrameImageMode::kEncoded) {
      image.set_encoded(ReadFileBytes(f.path.string()));
    } else {
      const cv::Mat gray = cv::imread(f.path.string(), cv::IMREAD_GRAYSCALE);
      if (gray.empty()) throw Error(f.path.string() + ": not a readable image");
      v1::RawImage* raw = image.mutable_raw();
      raw->set_format(v1::PIXEL_FORMAT_GRAY8);
      raw->set_width(gray.cols);
      raw->set_height(gray.rows);
      std::string* data = raw->mutable_data();
      data->resize(static_cast<size_t>(gray.cols) * gray.rows);
      for (int y = 0; y < gray.rows; ++y) {
        std::copy(gray.ptr<char>(y), gray.ptr<char>(y) + gray.cols, data->data() + static_cast<size_t>(y) * gray.cols);
      }
    }
    out.push_back(std::move(image));
  }
  return out;
}

v1::Frame FrameFromSequence(const Sequence& seq, size_t index, int64_t sequence_number, const std::string& session_id,
                            const v1::Image& image) {
  v1::Frame f;
  f.set_session_id(session_id);
  f.set_sequence(sequence_number);
  f.set_timestamp(seq.frames.at(index).timestamp);
  *f.mutable_image() = image;
  // The manifest's odometry is the camera's pose; the server wants the
  // robot's when the session has the mount (odom_from_robot).
  if (auto odom = OdometryAt(seq, seq.frames[index].timestamp)) {
    const Rigid3 odom_from_robot = seq.robot_from_cam ? *odom * seq.robot_from_cam->Inverse() : *odom;
    *f.mutable_odometry()->mutable_absolute() = ToPose(odom_from_robot);
  }
  return f;
}

std::optional<Rigid3> OdometryAt(const Sequence& seq, double t) { return At(seq.odometry, t); }
std::optional<Rigid3> GroundTruthAt(const Sequence& seq, double t) { return At(seq.groundtruth, t); }

}  // namespace ulysse::cli
