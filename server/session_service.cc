#include "server/session_service.h"

#include <openssl/evp.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <optional>
#include <set>

#include "core/base/error.h"
#include "core/estimators/correspondence_matches.h"
#include "core/estimators/initial_pose.h"
#include "core/scene/model_loader.h"
#include "server/convert.h"
#include "server/overlay.h"

namespace ulysse::server {
namespace {

using grpc::Status;
using grpc::StatusCode;

Status Invalid(const std::string& message) { return {StatusCode::INVALID_ARGUMENT, message}; }

double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// CPU time of the calling thread: what a frame's work costs, whatever else
// the machine is doing (wall-clock stage times grow under load).
double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

std::string Hex(const unsigned char* p, size_t n) {
  static const char* kDigits = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    s += kDigits[p[i] >> 4];
    s += kDigits[p[i] & 15];
  }
  return s;
}

// Paths of uploaded files: relative, no "..", no empty component.
bool ValidModelPath(const std::string& path) {
  if (path.empty() || path.front() == '/' || path.find('\0') != std::string::npos) return false;
  size_t start = 0;
  while (start <= path.size()) {
    const size_t end = std::min(path.find('/', start), path.size());
    const std::string part = path.substr(start, end - start);
    if (part.empty() || part == "..") return false;
    start = end + 1;
  }
  return true;
}

v1::ModelFormat FormatOf(const v1::UploadModelRequest& r) {
  if (r.format() != v1::MODEL_FORMAT_UNSPECIFIED) return r.format();
  if (r.files_size() == 0) return v1::MODEL_FORMAT_UNSPECIFIED;
  std::string p = r.files(0).path();
  std::transform(p.begin(), p.end(), p.begin(), [](unsigned char c) { return std::tolower(c); });
  auto ends = [&](const std::string& e) { return p.size() >= e.size() && p.compare(p.size() - e.size(), e.size(), e) == 0; };
  if (ends(".cao")) return v1::MODEL_FORMAT_CAO;
  if (ends(".obj")) return v1::MODEL_FORMAT_OBJ;
  return v1::MODEL_FORMAT_UNSPECIFIED;
}

}  // namespace

std::string ModelId(const v1::UploadModelRequest& request, v1::ModelFormat format) {
  // Canonical content: the format, the main file, then the parts by path;
  // every string length-prefixed so that no two uploads collide by framing.
  std::vector<const v1::ModelFile*> parts;
  for (int i = 1; i < request.files_size(); ++i) parts.push_back(&request.files(i));
  std::sort(parts.begin(), parts.end(), [](auto* a, auto* b) { return a->path() < b->path(); });
  parts.insert(parts.begin(), &request.files(0));
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
  auto feed = [&](const std::string& s) {
    const uint64_t n = s.size();
    EVP_DigestUpdate(ctx, &n, sizeof(n));
    EVP_DigestUpdate(ctx, s.data(), s.size());
  };
  feed(v1::ModelFormat_Name(format));
  for (const v1::ModelFile* f : parts) {
    feed(f->path());
    feed(f->content());
  }
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_DigestFinal_ex(ctx, digest, &n);
  EVP_MD_CTX_free(ctx);
  return "sha256:" + Hex(digest, n);
}

bool ParseModel(const v1::UploadModelRequest& request, v1::ModelFormat format, SiteModel* model,
                std::string* error) {
  try {
    if (format == v1::MODEL_FORMAT_CAO) {
      std::map<std::string, std::string> files;
      for (const auto& f : request.files()) files[f.path()] = f.content();
      *model = LoadCaoFromFiles(files, request.files(0).path());
    } else {
      if (request.files_size() != 1) {
        *error = "files: an .obj model is one file, got " + std::to_string(request.files_size());
        return false;
      }
      *model = LoadObjFromString(request.files(0).content(), request.files(0).path());
    }
  } catch (const std::exception& e) {
    *error = std::string("files: ") + e.what();
    return false;
  }
  if (model->edges.empty()) {
    *error = "files: the model has no edges";
    return false;
  }
  return true;
}

SessionService::SessionService(Storage* storage, Metrics* metrics, ServiceOptions options)
    : storage_(storage), metrics_(metrics), options_(std::move(options)),
      relocalizations_(std::make_unique<RelocalizationQueue>()) {}

Status SessionService::PrepareLocalizer(Runtime& rt) {
  // The camera's height and tilt for planar global localization: from the
  // mount, else from the session's pose (a session created with one).
  const v1::Session& s = rt.record.session();
  if (s.motion().has_robot_from_cam()) {
    rt.localizer->SetCameraLevel(LevelOfMount(rt.motion.robot_from_cam));
  } else if (s.initial_method() != "global") {
    Rigid3 pose;
    std::string error;
    if (ToRigid3(s.world_from_cam(), "world_from_cam", &pose, &error)) {
      rt.localizer->SetCameraLevel(LevelOfPose(pose, rt.motion.up));
    }
  }
  return Status::OK;
}

void SessionService::SubmitRelocalization(const std::shared_ptr<Runtime>& rt, int64_t sequence) {
  std::optional<RelocalizationRequest> request = rt->localizer->TakeRelocalizationRequest();
  if (!request) return;
  const std::string id = rt->record.session().session_id();
  std::weak_ptr<Runtime> weak = rt;
  auto shared_request = std::make_shared<RelocalizationRequest>(std::move(*request));
  relocalizations_->Submit(id, [weak, shared_request, sequence] {
    const auto t0 = std::chrono::steady_clock::now();
    RelocalizeResult r = shared_request->relocalizer->Run(std::move(shared_request->segments));
    r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (auto rt = weak.lock()) {
      std::lock_guard lock(rt->mutex);
      rt->relocalized = std::move(r);
      rt->relocalized_step = shared_request->step;
      rt->relocalized_sequence = sequence;
    }
  });
}

int SessionService::ActiveSessions() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(sessions_.size());
}

void SessionService::PublishSessionCount() {
  if (metrics_) metrics_->SetActiveSessions(ActiveSessions());
}

// ---------------------------------------------------------------- models

Status SessionService::UploadModel(const v1::UploadModelRequest& request, v1::Model* out) {
  if (request.files_size() == 0) return Invalid("files: at least the main model file is required");
  int64_t total = 0;
  std::set<std::string> paths;
  for (int i = 0; i < request.files_size(); ++i) {
    const auto& f = request.files(i);
    const std::string field = "files[" + std::to_string(i) + "].path";
    if (!ValidModelPath(f.path())) {
      return Invalid(field + ": must be a relative path without '..' or empty parts, got '" + f.path() + "'");
    }
    if (!paths.insert(f.path()).second) return Invalid(field + ": duplicate path '" + f.path() + "'");
    total += static_cast<int64_t>(f.content().size());
  }
  if (total > options_.max_model_bytes) {
    return Invalid("files: " + std::to_string(total) + " bytes exceed the model limit of " +
                   std::to_string(options_.max_model_bytes));
  }
  if (request.name().size() > 256) return Invalid("name: longer than 256 characters");
  const v1::ModelFormat format = FormatOf(request);
  if (format != v1::MODEL_FORMAT_CAO && format != v1::MODEL_FORMAT_OBJ) {
    return Invalid("format: unspecified and files[0].path ends neither in .cao nor .obj");
  }
  const std::string id = ModelId(request, format);
  if (auto existing = storage_->GetModel(id)) {
    out->ParseFromString(existing->summary_blob);
    out->set_already_existed(true);
    return Status::OK;
  }
  SiteModel model;
  std::string error;
  if (!ParseModel(request, format, &model, &error)) return Invalid(error);
  model.name = request.name();

  v1::Model summary;
  summary.set_model_id(id);
  summary.set_name(request.name());
  summary.set_format(format);
  summary.set_vertex_count(static_cast<int>(model.vertices.size()));
  summary.set_edge_count(static_cast<int>(model.edges.size()));
  summary.set_face_count(static_cast<int>(model.faces.size()));
  for (const auto& w : model.warnings) summary.add_warnings(w);
  summary.set_size_bytes(total);

  ModelRecord record;
  record.model_id = id;
  record.name = request.name();
  record.format = format == v1::MODEL_FORMAT_CAO ? "cao" : "obj";
  request.SerializeToString(&record.files_blob);
  summary.SerializeToString(&record.summary_blob);
  record.size_bytes = total;
  const bool inserted = storage_->PutModel(record);
  {
    std::lock_guard lock(mutex_);
    models_.emplace(id, std::make_shared<const SiteModel>(std::move(model)));
  }
  *out = summary;
  out->set_already_existed(!inserted);
  return Status::OK;
}

Status SessionService::GetModel(const v1::GetModelRequest& request, v1::Model* out) {
  if (request.model_id().empty()) return Invalid("model_id: is required");
  auto record = storage_->GetModel(request.model_id());
  if (!record) return {StatusCode::NOT_FOUND, "model_id: no model '" + request.model_id() + "'"};
  out->ParseFromString(record->summary_blob);
  out->set_already_existed(true);
  return Status::OK;
}

Status SessionService::LoadModel(const std::string& model_id, const std::string& field,
                                 std::shared_ptr<const SiteModel>* model) {
  if (model_id.empty()) return Invalid(field + ": is required");
  {
    std::lock_guard lock(mutex_);
    auto it = models_.find(model_id);
    if (it != models_.end()) {
      *model = it->second;
      return Status::OK;
    }
  }
  auto record = storage_->GetModel(model_id);
  if (!record) return {StatusCode::NOT_FOUND, field + ": no model '" + model_id + "'"};
  v1::UploadModelRequest files;
  if (!files.ParseFromString(record->files_blob)) {
    return {StatusCode::DATA_LOSS, "stored model '" + model_id + "' is corrupt"};
  }
  SiteModel parsed;
  std::string error;
  if (!ParseModel(files, record->format == "cao" ? v1::MODEL_FORMAT_CAO : v1::MODEL_FORMAT_OBJ, &parsed,
                  &error)) {
    return {StatusCode::DATA_LOSS, "stored model '" + model_id + "' no longer parses: " + error};
  }
  parsed.name = record->name;
  auto shared = std::make_shared<const SiteModel>(std::move(parsed));
  std::lock_guard lock(mutex_);
  *model = models_.emplace(model_id, shared).first->second;
  return Status::OK;
}

// ---------------------------------------------------------------- sessions

Status SessionService::InitialPose(const Runtime& rt, const v1::Pose* pose, const v1::Correspondences* corr,
                                   const std::string& field, Rigid3* world_from_cam, v1::Session* session) {
  if (pose) {
    const std::string f = field + "world_from_cam";
    std::string error;
    if (!ToRigid3(*pose, f, world_from_cam, &error)) return Invalid(error);
    session->set_initial_method("pose");
    session->set_initial_error_px(0);
    return Status::OK;
  }
  if (!corr) {
    return Invalid(field.empty() ? "initial: one of initial_world_from_cam or initial_correspondences is required"
                                 : "one of world_from_cam or correspondences is required");
  }
  const std::string f = field.empty() ? "initial_correspondences" : "correspondences";
  std::vector<Correspondence> correspondences;
  std::string error;
  if (!ToCorrespondences(*corr, f, &correspondences, &error)) return Invalid(error);
  for (size_t i = 0; i < correspondences.size(); ++i) {
    const auto& c = correspondences[i];
    const int n = static_cast<int>(rt.model->vertices.size());
    if (c.point_i >= n || c.point_j >= n) {
      return Invalid(f + ".items[" + std::to_string(i) + "]: point index out of range (the model has " +
                     std::to_string(n) + " points)");
    }
  }
  std::vector<LineMatch> matches;
  try {
    matches = MatchesFromCorrespondences(*rt.model, rt.camera, correspondences);
  } catch (const std::exception& e) {
    return Invalid(f + ": " + e.what());
  }
  const InitialPoseResult result = EstimateInitialPose(matches, rt.camera);
  if (!result.ok || !result.refined.cam_from_world.IsFinite()) {
    return Invalid(f + ": no initial pose found (" + result.message + ")");
  }
  *world_from_cam = result.refined.cam_from_world.Inverse();
  session->set_initial_method("correspondences");
  session->set_initial_error_px(result.refined.mean_error_px);
  return Status::OK;
}

Status SessionService::CreateSession(const v1::CreateSessionRequest& request, v1::Session* out) {
  std::string error;
  if (!ValidateId(request.session_id(), "session_id", &error)) return Invalid(error);
  auto rt = std::make_shared<Runtime>();
  if (!request.has_camera()) return Invalid("camera: is required");
  if (!ToCamera(request.camera(), "camera", &rt->camera, &error)) return Invalid(error);
  if (!ToMotion(request.motion(), "motion", &rt->motion, &error)) return Invalid(error);
  if (!ToTrackerConfig(request.tracker_config_yaml(), "tracker_config_yaml", &rt->config, &error)) {
    return Invalid(error);
  }
  const bool global = request.initial_case() == v1::CreateSessionRequest::INITIAL_NOT_SET;
  if (global && rt->motion.model == MotionModel::kPlanar && !request.motion().has_robot_from_cam()) {
    return Invalid(
        "motion.robot_from_cam: a planar session created without a pose localizes itself, and needs the camera "
        "mount (robot frame on the floor, y up) for the camera's height and tilt; or give "
        "initial_world_from_cam or initial_correspondences");
  }
  if (Status s = LoadModel(request.model_id(), "model_id", &rt->model); !s.ok()) return s;
  if (storage_->CountSessions() >= options_.max_sessions) {
    return {StatusCode::RESOURCE_EXHAUSTED,
            "the server holds its maximum of " + std::to_string(options_.max_sessions) + " sessions"};
  }
  if (storage_->GetSession(request.session_id())) {
    return {StatusCode::ALREADY_EXISTS, "session_id: session '" + request.session_id() + "' already exists"};
  }

  v1::Session& session = *rt->record.mutable_session();
  session.set_session_id(request.session_id());
  session.set_model_id(request.model_id());
  FromCamera(rt->camera, session.mutable_camera());
  *session.mutable_motion() = request.motion();
  session.set_tracker_config_yaml(request.tracker_config_yaml());
  Rigid3 world_from_cam;
  const v1::Pose* pose = request.has_initial_world_from_cam() ? &request.initial_world_from_cam() : nullptr;
  const v1::Correspondences* corr =
      request.has_initial_correspondences() ? &request.initial_correspondences() : nullptr;
  if (global) {
    session.set_initial_method("global");
  } else if (pose) {
    std::string e;
    if (!ToRigid3(*pose, "initial_world_from_cam", &world_from_cam, &e)) return Invalid(e);
    session.set_initial_method("pose");
  } else if (Status s = InitialPose(*rt, nullptr, corr, "", &world_from_cam, &session); !s.ok()) {
    return s;
  }
  rt->localizer = std::make_unique<Localizer>(rt->model, rt->camera, rt->config, rt->motion);
  if (auto why = rt->localizer->Check()) return Invalid("tracker_config_yaml: " + *why);
  FromRigid3(world_from_cam, session.mutable_world_from_cam());
  if (Status s = PrepareLocalizer(*rt); !s.ok()) return s;
  if (global) {
    rt->localizer->ResetGlobal();
    session.set_status(v1::TRACK_STATUS_LOST);
    session.set_reason("no pose yet: the session localizes itself from its first frames");
  } else {
    rt->localizer->Reset(world_from_cam);
    session.set_status(v1::TRACK_STATUS_OK);
  }
  session.set_last_sequence(-1);
  const double now = UnixNow();
  session.set_created_unix_s(now);
  session.set_updated_unix_s(now);
  FromLocalizerState(rt->localizer->state(), rt->record.mutable_state());

  SessionRow row{request.session_id(), request.model_id(), -1, RecordBlob(*rt)};
  if (!storage_->CreateSession(row)) {
    return {StatusCode::ALREADY_EXISTS, "session_id: session '" + request.session_id() + "' already exists"};
  }
  {
    std::lock_guard lock(mutex_);
    sessions_[request.session_id()] = rt;
  }
  PublishSessionCount();
  FillSession(*rt, false, out);
  return Status::OK;
}

std::string SessionService::RecordBlob(const Runtime& rt) const {
  std::string blob;
  rt.record.SerializeToString(&blob);
  return blob;
}

Status SessionService::GetRuntime(const std::string& session_id, const std::string& field,
                                  std::shared_ptr<Runtime>* out) {
  std::string error;
  if (!ValidateId(session_id, field, &error)) return Invalid(error);
  {
    std::lock_guard lock(mutex_);
    auto it = sessions_.find(session_id);
    if (it != sessions_.end()) {
      *out = it->second;
      return Status::OK;
    }
  }
  std::lock_guard load(load_mutex_);
  {
    std::lock_guard lock(mutex_);  // loaded by another thread meanwhile?
    auto it = sessions_.find(session_id);
    if (it != sessions_.end()) {
      *out = it->second;
      return Status::OK;
    }
  }
  auto row = storage_->GetSession(session_id);
  if (!row) return {StatusCode::NOT_FOUND, field + ": no session '" + session_id + "'"};
  auto rt = std::make_shared<Runtime>();
  const std::string corrupt = "stored session '" + session_id + "' is corrupt: ";
  if (!rt->record.ParseFromString(row->record_blob)) return {StatusCode::DATA_LOSS, corrupt + "unreadable"};
  rt->last_sequence = rt->record.session().last_sequence();
  const v1::Session& s = rt->record.session();
  if (Status st = LoadModel(s.model_id(), "model_id", &rt->model); !st.ok()) return st;
  if (!ToCamera(s.camera(), "camera", &rt->camera, &error) || !ToMotion(s.motion(), "motion", &rt->motion, &error) ||
      !ToTrackerConfig(s.tracker_config_yaml(), "tracker_config_yaml", &rt->config, &error)) {
    return {StatusCode::DATA_LOSS, corrupt + error};
  }
  LocalizerState state;
  if (!ToLocalizerState(rt->record.state(), &state, &error)) return {StatusCode::DATA_LOSS, corrupt + error};
  rt->localizer = std::make_unique<Localizer>(rt->model, rt->camera, rt->config, rt->motion);
  rt->localizer->Restore(state);
  if (Status st = PrepareLocalizer(*rt); !st.ok()) return st;
  for (auto& [seq, blob] : storage_->RecentResults(session_id, options_.history_size)) {
    if (v1::Localization r; r.ParseFromString(blob)) rt->recent.emplace(seq, std::move(blob));
  }
  {
    std::lock_guard lock(mutex_);
    sessions_[session_id] = rt;
  }
  PublishSessionCount();
  *out = rt;
  return Status::OK;
}

void SessionService::FillSession(const Runtime& rt, bool with_last, v1::Session* out) const {
  *out = rt.record.session();
  if (with_last && !rt.recent.empty()) out->mutable_last()->ParseFromString(rt.recent.rbegin()->second);
}

Status SessionService::GetSession(const v1::GetSessionRequest& request, v1::Session* out) {
  if (storage_->Shared()) return GetSessionFromStore(request, out);
  std::shared_ptr<Runtime> rt;
  if (Status s = GetRuntime(request.session_id(), "session_id", &rt); !s.ok()) return s;
  std::lock_guard lock(rt->mutex);
  if (rt->deleted) return {StatusCode::NOT_FOUND, "session_id: no session '" + request.session_id() + "'"};
  FillSession(*rt, true, out);
  return Status::OK;
}

Status SessionService::ListSessions(const v1::ListSessionsRequest& request, v1::ListSessionsResponse* out) {
  if (request.page_size() < 0 || request.page_size() > 1000) {
    return Invalid("page_size: must be in 0..1000, got " + std::to_string(request.page_size()));
  }
  const int size = request.page_size() == 0 ? 100 : request.page_size();
  std::string after;
  if (!request.page_token().empty()) {
    // The token is the last id of the previous page, prefixed to tell it from garbage.
    if (request.page_token().rfind("after:", 0) != 0) return Invalid("page_token: not a token of ListSessions");
    after = request.page_token().substr(6);
  }
  auto rows = storage_->ListSessions(after, size + 1);
  const bool more = static_cast<int>(rows.size()) > size;
  if (more) rows.resize(size);
  for (const SessionRow& row : rows) {
    std::shared_ptr<Runtime> rt;
    {
      std::lock_guard lock(mutex_);
      auto it = sessions_.find(row.session_id);
      if (it != sessions_.end()) rt = it->second;
    }
    if (rt && !storage_->Shared()) {
      std::lock_guard lock(rt->mutex);
      if (rt->deleted) continue;
      FillSession(*rt, false, out->add_sessions());
    } else {
      internal::SessionRecord record;
      if (record.ParseFromString(row.record_blob)) *out->add_sessions() = record.session();
    }
  }
  if (more && !rows.empty()) out->set_next_page_token("after:" + rows.back().session_id);
  return Status::OK;
}

Status SessionService::DeleteSession(const v1::DeleteSessionRequest& request) {
  std::string error;
  if (!ValidateId(request.session_id(), "session_id", &error)) return Invalid(error);
  std::shared_ptr<Runtime> rt;
  {
    std::lock_guard lock(mutex_);
    auto it = sessions_.find(request.session_id());
    if (it != sessions_.end()) rt = it->second;
  }
  std::unique_lock<std::mutex> rt_lock;
  if (rt) rt_lock = std::unique_lock(rt->mutex);
  if (!storage_->DeleteSession(request.session_id())) {
    return {StatusCode::NOT_FOUND, "session_id: no session '" + request.session_id() + "'"};
  }
  if (rt) rt->deleted = true;
  {
    std::lock_guard lock(mutex_);
    sessions_.erase(request.session_id());
  }
  PublishSessionCount();
  return Status::OK;
}

Status SessionService::ResetPose(const v1::ResetPoseRequest& request, v1::Session* out) {
  std::shared_ptr<Runtime> rt;
  if (Status s = GetOwnedRuntime(request.session_id(), "session_id", &rt, /*force=*/true); !s.ok()) return s;
  std::lock_guard lock(rt->mutex);
  if (rt->deleted) return {StatusCode::NOT_FOUND, "session_id: no session '" + request.session_id() + "'"};
  v1::Session updated = rt->record.session();
  Rigid3 world_from_cam;
  const v1::Pose* pose = request.has_world_from_cam() ? &request.world_from_cam() : nullptr;
  const v1::Correspondences* corr = request.has_correspondences() ? &request.correspondences() : nullptr;
  if (Status s = InitialPose(*rt, pose, corr, pose ? "" : "reset", &world_from_cam, &updated); !s.ok()) {
    return s;
  }
  // Applied to a copy first: if the store refuses, nothing changed.
  internal::SessionRecord record = rt->record;
  const LocalizerState before = rt->localizer->state();
  rt->localizer->Reset(world_from_cam);
  rt->relocalized.reset();  // an operator's pose overrides a relocalization still to adopt
  FromRigid3(world_from_cam, updated.mutable_world_from_cam());
  updated.set_status(v1::TRACK_STATUS_OK);
  updated.set_reason("pose reset by an operator");
  updated.set_updated_unix_s(UnixNow());
  *record.mutable_session() = updated;
  FromLocalizerState(rt->localizer->state(), record.mutable_state());
  std::string blob;
  record.SerializeToString(&blob);
  try {
    storage_->UpdateSession({request.session_id(), updated.model_id(), updated.last_sequence(), blob});
  } catch (const std::exception& e) {
    rt->localizer->Restore(before);
    return {StatusCode::INTERNAL, std::string("storage: ") + e.what()};
  }
  rt->record = std::move(record);
  rt->last_sequence = rt->record.session().last_sequence();
  FillSession(*rt, true, out);
  return Status::OK;
}

Status SessionService::GetOverlay(const v1::GetOverlayRequest& request, v1::Overlay* out) {
  if (Status s = OverlayHere(request.session_id()); !s.ok()) return s;
  std::shared_ptr<Runtime> rt;
  if (Status s = GetRuntime(request.session_id(), "session_id", &rt); !s.ok()) return s;
  std::lock_guard lock(rt->mutex);
  if (rt->deleted) return {StatusCode::NOT_FOUND, "session_id: no session '" + request.session_id() + "'"};
  auto it = rt->recent.find(rt->last_image_sequence);
  if (rt->last_image.empty() || it == rt->recent.end()) {
    return {StatusCode::FAILED_PRECONDITION,
            "session '" + request.session_id() + "' has no frame since the server started"};
  }
  v1::Localization last;
  if (!last.ParseFromString(it->second)) return {StatusCode::INTERNAL, "the last result could not be read"};
  std::string png = RenderOverlayPng(rt->last_image, *rt->model, rt->camera, last);
  if (png.empty()) return {StatusCode::INTERNAL, "the overlay could not be encoded"};
  out->set_png(std::move(png));
  out->set_sequence(rt->last_image_sequence);
  return Status::OK;
}

// ---------------------------------------------------------------- frames

bool SessionService::IsResend(const std::string& session_id, int64_t sequence) const {
  std::lock_guard lock(mutex_);
  auto it = sessions_.find(session_id);
  return it != sessions_.end() && sequence <= it->second->last_sequence.load();
}

void SessionService::ProcessFrame(const v1::Frame& frame, const FrameTiming& timing, FrameDone done) {
  auto refuse = [&](const Status& s) { done(s, v1::Localization()); };
  std::shared_ptr<Runtime> rt;
  if (Status s = GetOwnedRuntime(frame.session_id(), "frame.session_id", &rt); !s.ok()) return refuse(s);
  if (frame.sequence() < 0) {
    return refuse(Invalid("frame.sequence: must be >= 0, got " + std::to_string(frame.sequence())));
  }
  if (!std::isfinite(frame.timestamp())) return refuse(Invalid("frame.timestamp: must be a finite number"));

  std::unique_lock lock(rt->mutex);
  if (rt->deleted) return refuse({StatusCode::NOT_FOUND, "frame.session_id: no session '" + frame.session_id() + "'"});
  const int64_t last = rt->record.session().last_sequence();
  if (frame.sequence() <= last) {
    // A resent frame: the stored result, nothing changes. Its commit may
    // still be pending: a barrier answers once it is durable.
    std::optional<std::string> blob;
    auto it = rt->recent.find(frame.sequence());
    if (it != rt->recent.end()) blob = it->second;
    lock.unlock();
    if (!blob) blob = storage_->GetResult(frame.session_id(), frame.sequence());
    auto reply = std::make_shared<v1::Localization>();
    if (!blob || !reply->ParseFromString(*blob)) {
      return refuse({StatusCode::OUT_OF_RANGE,
                     "frame.sequence: " + std::to_string(frame.sequence()) + " is older than the last processed frame " +
                         std::to_string(last) + " of session '" + frame.session_id() +
                         "' and not in the stored history"});
    }
    if (metrics_) metrics_->FrameReplayed();
    reply->set_replayed(true);
    storage_->CommitFrameAsync({}, [reply, done](const std::string& error) {
      if (!error.empty()) return done({StatusCode::INTERNAL, "storage: " + error}, v1::Localization());
      done(Status::OK, std::move(*reply));
    });
    return;
  }

  const double cpu_start_ms = ThreadCpuMs();
  Odometry odometry;
  std::string error;
  if (!ToOdometry(frame, &odometry, &error)) return refuse(Invalid(error));
  const auto t_decode = std::chrono::steady_clock::now();
  cv::Mat gray;
  if (!DecodeImage(frame.image(), options_.image, rt->camera.width, rt->camera.height, &gray, &error)) {
    return refuse(Invalid(error));
  }
  const double decode_ms = MsSince(t_decode);

  // A background relocalization finished: this frame starts from its answer.
  std::optional<RelocalizeResult> relocalized;
  if (rt->relocalized) {
    relocalized = std::move(rt->relocalized);
    rt->relocalized.reset();
    rt->localizer->AcceptRelocalization(*relocalized, rt->relocalized_step);
  }
  const LocalizerState before = rt->localizer->state();
  const double cpu_track_start_ms = ThreadCpuMs();
  StepResult step;
  if (frame.force_m3() && rt->config.strategy != "m3") {
    TrackerConfig m3 = rt->config;
    m3.strategy = "m3";
    Localizer forced(rt->model, rt->camera, m3, rt->motion);
    forced.Restore(before);
    step = forced.Step(gray, odometry, frame.timestamp());
    rt->localizer->Restore(forced.state());
  } else {
    step = rt->localizer->Step(gray, odometry, frame.timestamp());
  }
  if (relocalized && !step.relocalization) step.relocalization = relocalized;
  // Still localizing: the step asked again, or a job of this session runs.
  const bool localizing = step.wants_relocalization || relocalizations_->Busy(frame.session_id());
  SubmitRelocalization(rt, frame.sequence());

  const double track_cpu_ms = ThreadCpuMs() - cpu_track_start_ms;

  auto result = std::make_shared<v1::Localization>();
  FromStepResult(step, result.get());
  result->set_localizing(localizing);
  if (relocalized && step.relocalization && result->has_relocalization()) {
    result->mutable_relocalization()->set_frame_sequence(rt->relocalized_sequence);
  }
  result->set_session_id(frame.session_id());
  result->set_sequence(frame.sequence());
  result->set_timestamp(frame.timestamp());
  result->set_server_receive_unix_s(timing.receive_unix_s);
  auto* times = result->mutable_times();
  times->set_queue_ms(std::chrono::duration<double, std::milli>(timing.started - timing.received).count());
  times->set_decode_ms(decode_ms);
  times->set_track_cpu_ms(track_cpu_ms);

  internal::SessionRecord record = rt->record;
  v1::Session& s = *record.mutable_session();
  s.set_last_sequence(frame.sequence());
  *s.mutable_world_from_cam() = result->world_from_cam();
  s.set_status(result->status());
  s.set_reason(result->reason());
  s.set_updated_unix_s(UnixNow());
  v1::SessionStats& st = *s.mutable_stats();
  st.set_frames(st.frames() + 1);
  if (step.status == TrackStatus::kOk) st.set_ok(st.ok() + 1);
  if (step.status == TrackStatus::kDegraded) st.set_degraded(st.degraded() + 1);
  if (step.status == TrackStatus::kLost) st.set_lost(st.lost() + 1);
  const int64_t tracked = st.ok() + st.degraded();
  if (step.status != TrackStatus::kLost && tracked > 0 && std::isfinite(step.mean_error_px)) {
    st.set_mean_error_px(st.mean_error_px() + (step.mean_error_px - st.mean_error_px()) / tracked);
  }
  FromLocalizerState(rt->localizer->state(), record.mutable_state());

  FrameCommit commit;
  commit.session_id = frame.session_id();
  commit.sequence = frame.sequence();
  commit.epoch = rt->epoch;
  commit.previous_sequence = last;
  result->SerializeToString(&commit.result_blob);
  record.SerializeToString(&commit.record_blob);

  // The in-memory state moves on now (the next frame of the session may be
  // processed while this one commits); the reply waits for durability.
  rt->record = std::move(record);
  rt->last_sequence = rt->record.session().last_sequence();
  rt->recent.emplace(frame.sequence(), commit.result_blob);
  while (static_cast<int>(rt->recent.size()) > options_.history_size) rt->recent.erase(rt->recent.begin());
  rt->last_image = gray;
  rt->last_image_sequence = frame.sequence();
  std::string overlay;
  if (frame.want_overlay()) overlay = RenderOverlayPng(gray, *rt->model, rt->camera, *result);
  lock.unlock();
  const double worker_cpu_ms = ThreadCpuMs() - cpu_start_ms;

  const auto t_persist = std::chrono::steady_clock::now();
  const double track_ms = step.times.total_ms;
  const double queue_ms = times->queue_ms();
  const std::string status_label = step.status == TrackStatus::kOk ? "ok" : step.status == TrackStatus::kDegraded ? "degraded" : "lost";
  Metrics* metrics = metrics_;
  const auto received = timing.received;
  const std::string session_id = frame.session_id();
  auto self_runtime = rt;
  const int64_t epoch = rt->epoch;
  storage_->CommitFrameAsync(std::move(commit), [=, this](const StoreError& err) {
    if (!err.empty()) {
      // Memory is ahead of the store: drop the runtime so that the next
      // request reloads the last durable state.
      {
        std::lock_guard l(mutex_);
        auto it = sessions_.find(session_id);
        if (it != sessions_.end() && it->second == self_runtime) sessions_.erase(it);
      }
      done(CommitRefusal(session_id, epoch, err), v1::Localization());
      return;
    }
    v1::Localization reply = std::move(*result);  // called once: the result is ours
    const double persist_ms = MsSince(t_persist);
    reply.mutable_times()->set_persist_ms(persist_ms);
    reply.mutable_times()->set_worker_cpu_ms(worker_cpu_ms);
    reply.set_server_reply_unix_s(UnixNow());
    if (!overlay.empty()) reply.set_overlay_png(overlay);
    if (metrics) metrics->FrameProcessed(status_label, queue_ms, decode_ms, track_ms, persist_ms, MsSince(received));
    done(Status::OK, std::move(reply));
  });
}

Status SessionService::ProcessFrameSync(const v1::Frame& frame, v1::Localization* result) {
  std::mutex m;
  std::condition_variable cv;
  bool finished = false;
  Status status;
  FrameTiming timing;
  timing.receive_unix_s = UnixNow();
  ProcessFrame(frame, timing, [&](const Status& s, v1::Localization r) {
    std::lock_guard lock(m);
    status = s;
    *result = std::move(r);
    finished = true;
    cv.notify_one();
  });
  std::unique_lock lock(m);
  cv.wait(lock, [&] { return finished; });
  return status;
}

}  // namespace ulysse::server
