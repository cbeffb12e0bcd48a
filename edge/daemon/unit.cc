// The unit's threads and its control channel (see unit.h).
#include "edge/daemon/unit.h"

#include <sys/eventfd.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <mutex>
#include <thread>

#include "common/base/log.h"
#include "common/wire/envelope.h"
#include "edge/net/publisher.h"

namespace lightcap::edge {
namespace {

LogCategory kLog("unit");
constexpr size_t kMaxOutbox = 256;  // processed frames waiting for the network thread (it drains them at once)

std::string Architecture() {
  utsname u{};
  return uname(&u) == 0 ? std::string(u.machine) : "unknown";
}

std::string Hostname() {
  char name[256] = {};
  return gethostname(name, sizeof name - 1) == 0 ? std::string(name) : "";
}

const char* ModeName(v1::Mode mode) {
  switch (mode) {
    case v1::MODE_IDLE:
      return "idle";
    case v1::MODE_CALIBRATION:
      return "calibration";
    case v1::MODE_TRACKING:
      return "tracking";
    default:
      return "unspecified";
  }
}

// State shared between the three threads.
class Pipeline {
 public:
  Pipeline(const EdgeConfig& config, std::unique_ptr<FrameSource> source, std::unique_ptr<FrameProcessor> processor,
           const std::atomic<bool>& stop)
      : config_(config), source_(std::move(source)), processor_(std::move(processor)), stop_(stop) {
    settings_.mode = config.mode;
    event_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  }
  ~Pipeline() {
    if (event_fd_ >= 0) close(event_fd_);
  }

  UnitResult Run(const std::optional<CurveKeys>& keys);

 private:
  void CaptureLoop();
  void ProcessLoop();
  void Wake() {
    const uint64_t one = 1;
    [[maybe_unused]] ssize_t n = write(event_fd_, &one, sizeof one);
  }
  void OnHostMessage(wire::DecodeStatus status, const v1::Envelope& envelope, const std::string& why);
  v1::CommandAck Apply(const v1::Command& command);
  void PublishHeartbeat();
  v1::UnitHello MakeHello() const;

  const EdgeConfig& config_;
  std::unique_ptr<FrameSource> source_;
  std::unique_ptr<FrameProcessor> processor_;
  const std::atomic<bool>& stop_;
  Publisher publisher_;
  int event_fd_ = -1;
  const int64_t start_ns_ = MonotonicNowNs();

  // capture → processing
  std::mutex frames_mutex_;
  std::condition_variable frames_ready_;
  std::condition_variable frames_space_;  // for sources that are not live (FrameSource::live)
  std::deque<Frame> frames_;
  bool capture_done_ = false;
  std::string capture_error_;
  std::atomic<uint64_t> frames_captured_{0}, frames_dropped_{0}, frames_processed_{0}, frames_failed_{0};

  // processing → network
  std::mutex outbox_mutex_;
  std::condition_variable outbox_space_;  // for sources that are not live: processing waits instead of dropping
  std::deque<v1::Envelope> outbox_;
  std::atomic<bool> processing_done_{false};

  // host → processing (commands), and the period's detection times
  mutable std::mutex settings_mutex_;
  ProcessorSettings settings_;
  double period_detect_sum_ms_ = 0.0, period_detect_max_ms_ = 0.0;
  uint64_t period_detect_count_ = 0;

  // network thread only
  uint64_t control_rejected_ = 0;
  uint64_t last_processed_ = 0;
  int64_t last_heartbeat_ns_ = 0;
  RateLimiter reject_limiter_{std::chrono::milliseconds(2000)};
};

void Pipeline::CaptureLoop() {
  std::string why;
  while (!stop_.load()) {
    Frame frame;
    const SourceStatus status = source_->Next(&frame, 100, &why);
    if (status == SourceStatus::kTimeout) continue;
    if (status == SourceStatus::kEnd) break;
    if (status == SourceStatus::kError) {
      std::lock_guard<std::mutex> lock(frames_mutex_);
      capture_error_ = why;
      break;
    }
    ++frames_captured_;
    {
      std::unique_lock<std::mutex> lock(frames_mutex_);
      if (!source_->live()) {
        frames_space_.wait(lock, [this] { return frames_.size() < config_.frame_queue || stop_.load(); });
      }
      if (frames_.size() >= config_.frame_queue) {
        frames_.pop_front();  // the oldest waiting frame is the least useful one
        ++frames_dropped_;
      }
      frames_.push_back(std::move(frame));
    }
    frames_ready_.notify_one();
  }
  {
    std::lock_guard<std::mutex> lock(frames_mutex_);
    capture_done_ = true;
  }
  frames_ready_.notify_one();
}

void Pipeline::ProcessLoop() {
  for (;;) {
    Frame frame;
    {
      std::unique_lock<std::mutex> lock(frames_mutex_);
      frames_ready_.wait(lock, [this] { return !frames_.empty() || capture_done_; });
      if (frames_.empty()) break;
      frame = std::move(frames_.front());
      frames_.pop_front();
    }
    frames_space_.notify_one();
    ProcessorSettings settings;
    {
      std::lock_guard<std::mutex> lock(settings_mutex_);
      settings = settings_;
    }
    if (settings.mode != v1::MODE_CALIBRATION && settings.mode != v1::MODE_TRACKING) continue;
    v1::Envelope envelope;
    v1::FeatureFrame* features = envelope.mutable_features();
    std::string why;
    const int64_t t0 = MonotonicNowNs();
    if (!processor_->Process(frame, settings, features, &why)) {
      ++frames_failed_;
      uint64_t suppressed = 0;
      static RateLimiter limiter(std::chrono::milliseconds(5000));
      if (limiter.Allow(&suppressed)) {
        LC_LOG(kLog, Warning) << "unit " << config_.unit_id << ": frame " << frame.frame_index
                              << " not processed: " << why
                              << (suppressed ? " (+" + std::to_string(suppressed) + " more)" : "");
      }
      continue;
    }
    const double detect_ms = static_cast<double>(MonotonicNowNs() - t0) * 1e-6;
    features->set_detect_time_ms(detect_ms);
    envelope.mutable_header()->set_capture_timestamp_ns(frame.capture_timestamp_ns);
    ++frames_processed_;
    {
      std::lock_guard<std::mutex> lock(settings_mutex_);
      period_detect_sum_ms_ += detect_ms;
      period_detect_max_ms_ = std::max(period_detect_max_ms_, detect_ms);
      ++period_detect_count_;
    }
    {
      std::unique_lock<std::mutex> lock(outbox_mutex_);
      if (!source_->live()) outbox_space_.wait(lock, [this] { return outbox_.size() < kMaxOutbox; });
      if (outbox_.size() >= kMaxOutbox) {
        ++frames_dropped_;
        continue;
      }
      outbox_.push_back(std::move(envelope));
    }
    Wake();
  }
  processing_done_ = true;
  Wake();
}

v1::UnitHello Pipeline::MakeHello() const {
  v1::UnitHello hello;
  const SourceInfo info = source_->info();
  hello.set_camera_id(config_.camera_id);
  hello.set_software_version(LIGHTCAP_VERSION);
  hello.set_hostname(Hostname());
  hello.set_source_kind(info.kind);
  hello.set_source_detail(info.detail);
  hello.mutable_image_size()->set_width(static_cast<uint32_t>(info.width));
  hello.mutable_image_size()->set_height(static_cast<uint32_t>(info.height));
  hello.set_nominal_fps(info.nominal_fps);
  std::lock_guard<std::mutex> lock(settings_mutex_);
  hello.set_mode(settings_.mode);
  hello.set_architecture(Architecture());
  hello.set_uptime_s(static_cast<double>(MonotonicNowNs() - start_ns_) * 1e-9);
  return hello;
}

v1::CommandAck Pipeline::Apply(const v1::Command& command) {
  v1::CommandAck ack;
  ack.set_command_id(command.command_id());
  const auto fail = [&ack](const std::string& error) {
    ack.set_ok(false);
    ack.set_error(error);
    return ack;
  };
  if (!command.target_unit_id().empty() && command.target_unit_id() != config_.unit_id) {
    return fail("command for unit '" + command.target_unit_id() + "', this is '" + config_.unit_id + "'");
  }
  if (command.has_set_mode()) {
    const v1::Mode mode = command.set_mode().mode();
    if (mode != v1::MODE_IDLE && mode != v1::MODE_CALIBRATION && mode != v1::MODE_TRACKING) {
      return fail("set_mode: mode must be idle, calibration or tracking");
    }
    std::lock_guard<std::mutex> lock(settings_mutex_);
    settings_.mode = mode;
    settings_.pattern_every_nth_frame = std::max<uint32_t>(1, command.set_mode().pattern_every_nth_frame());
    LC_LOG(kLog, Info) << "unit " << config_.unit_id << ": mode " << ModeName(mode) << " (command "
                       << command.command_id() << ")";
  } else if (command.has_set_thresholds()) {
    const v1::SetThresholds& t = command.set_thresholds();
    std::lock_guard<std::mutex> lock(settings_mutex_);
    settings_.thresholds_given = true;
    settings_.min_marker_area_px = t.min_marker_area_px();
    settings_.max_marker_area_px = t.max_marker_area_px();
    settings_.min_marker_quality = t.min_marker_quality();
  } else if (command.has_set_exposure()) {
    const v1::SetExposure& e = command.set_exposure();
    if (!e.auto_exposure() && e.exposure_us() <= 0) return fail("set_exposure: exposure_us must be > 0 when not auto");
    std::string why;
    if (!source_->SetExposure({e.auto_exposure(), e.exposure_us(), e.analogue_gain()}, &why)) {
      return fail("set_exposure: " + why);
    }
  }
  ack.set_ok(true);
  return ack;
}

void Pipeline::OnHostMessage(wire::DecodeStatus status, const v1::Envelope& envelope, const std::string& why) {
  if (status == wire::DecodeStatus::kOk && envelope.has_command()) {
    v1::Envelope reply;
    *reply.mutable_ack() = Apply(envelope.command());
    publisher_.Publish(&reply, 0, Publisher::kAlwaysAdmit);
    return;
  }
  ++control_rejected_;
  const std::string reason = status == wire::DecodeStatus::kOk
                                 ? "not a command (payload " + std::to_string(envelope.payload_case()) + ")"
                                 : std::string(wire::DecodeStatusName(status)) + ": " + why;
  // A command that parsed but failed validation still has an id: answer it, so the host hears why.
  if (status == wire::DecodeStatus::kInvalidPayload && envelope.has_command()) {
    v1::Envelope reply;
    reply.mutable_ack()->set_command_id(envelope.command().command_id());
    reply.mutable_ack()->set_ok(false);
    reply.mutable_ack()->set_error(why);
    publisher_.Publish(&reply, 0, Publisher::kAlwaysAdmit);
  }
  uint64_t suppressed = 0;
  if (reject_limiter_.Allow(&suppressed)) {
    LC_LOG(kLog, Warning) << "unit " << config_.unit_id << ": control message rejected (" << reason << ")"
                          << (suppressed ? ", " + std::to_string(suppressed) + " more since the last report" : "");
  }
}

void Pipeline::PublishHeartbeat() {
  const int64_t now = MonotonicNowNs();
  const double period_s = std::max(1e-3, static_cast<double>(now - last_heartbeat_ns_) * 1e-9);
  last_heartbeat_ns_ = now;
  v1::Envelope envelope;
  v1::Heartbeat* hb = envelope.mutable_heartbeat();
  v1::UnitStats* s = hb->mutable_stats();
  const uint64_t processed = frames_processed_.load();
  s->set_frames_captured(frames_captured_.load());
  s->set_frames_processed(processed);
  s->set_frames_dropped(frames_dropped_.load() + source_->dropped_frames());
  s->set_fps(static_cast<double>(processed - last_processed_) / period_s);
  last_processed_ = processed;
  {
    std::lock_guard<std::mutex> lock(settings_mutex_);
    hb->set_mode(settings_.mode);
    s->set_detect_time_ms_mean(period_detect_count_ ? period_detect_sum_ms_ / period_detect_count_ : 0.0);
    s->set_detect_time_ms_max(period_detect_max_ms_);
    period_detect_sum_ms_ = period_detect_max_ms_ = 0.0;
    period_detect_count_ = 0;
  }
  s->set_control_messages_rejected(control_rejected_);
  if (const std::optional<double> t = ReadBoardTemperatureC()) {
    s->set_has_temperature(true);
    s->set_temperature_c(*t);
  }
  hb->set_uptime_s(static_cast<double>(now - start_ns_) * 1e-9);
  // Delivery counters as they stand when the heartbeat is made; this heartbeat's own sequence is the next one.
  const DeliveryStats& d = publisher_.stats();
  s->set_messages_sent(d.messages_sent);
  s->set_messages_dropped(d.messages_dropped);
  s->set_messages_unconfirmed(d.messages_unconfirmed);
  s->set_messages_resent(d.messages_resent);
  s->set_reconnects(d.reconnects);
  s->set_handshake_failures(d.handshake_failures);
  s->set_send_queue_depth(static_cast<uint32_t>(d.buffer_messages));
  s->set_resend_buffer_bytes(static_cast<uint32_t>(std::min<size_t>(d.buffer_bytes, UINT32_MAX)));
  publisher_.FillAbandoned(hb->mutable_abandoned());
  publisher_.Publish(&envelope, 0, Publisher::kAlwaysAdmit);
}

UnitResult Pipeline::Run(const std::optional<CurveKeys>& keys) {
  UnitResult result;
  std::string why;
  if (event_fd_ < 0) return {1, "unit " + config_.unit_id + ": eventfd failed"};
  if (!source_->Start(&why)) {
    source_->Stop();
    return {1, why};
  }
  PublisherOptions options;
  options.unit_id = config_.unit_id;
  options.boot_id = wire::NewBootId();
  options.endpoint = config_.endpoint;
  options.keys = keys;
  options.delivery = config_.delivery;
  options.make_hello = [this] { return MakeHello(); };
  if (!publisher_.Open(options, &why)) {
    source_->Stop();
    return {1, "unit " + config_.unit_id + ": " + why};
  }
  const SourceInfo info = source_->info();
  LC_LOG(kLog, Info) << "unit " << config_.unit_id << " (boot " << options.boot_id << "): " << info.kind << " "
                     << info.detail << " " << info.width << "x" << info.height << ", processor " << processor_->name()
                     << ", host " << config_.endpoint << (keys ? " (CURVE)" : " (plaintext)");
  last_heartbeat_ns_ = start_ns_;
  std::thread capture([this] { CaptureLoop(); });
  std::thread process([this] { ProcessLoop(); });

  const auto handler = [this](wire::DecodeStatus s, const v1::Envelope& e, const std::string& w) {
    OnHostMessage(s, e, w);
  };
  const int64_t period_ns = static_cast<int64_t>(config_.heartbeat_period_s * 1e9);
  int64_t next_heartbeat_ns = start_ns_ + period_ns;
  const auto drain_outbox = [this] {
    uint64_t counter = 0;
    [[maybe_unused]] ssize_t n = read(event_fd_, &counter, sizeof counter);
    std::deque<v1::Envelope> batch;
    {
      std::lock_guard<std::mutex> lock(outbox_mutex_);
      batch.swap(outbox_);
    }
    outbox_space_.notify_one();
    for (v1::Envelope& e : batch) publisher_.Publish(&e, e.header().capture_timestamp_ns(), Publisher::kDroppable);
  };
  for (;;) {
    const int64_t now = MonotonicNowNs();
    const int wait_ms = static_cast<int>(std::clamp<int64_t>((next_heartbeat_ns - now) / 1000000, 0, 50));
    publisher_.Poll(wait_ms, event_fd_, handler);
    drain_outbox();
    if (MonotonicNowNs() >= next_heartbeat_ns) {
      PublishHeartbeat();
      next_heartbeat_ns += period_ns;
      if (next_heartbeat_ns < MonotonicNowNs()) next_heartbeat_ns = MonotonicNowNs() + period_ns;
    }
    if (processing_done_.load()) break;  // the capture thread ended (stop, end of source, error) and all is processed
  }
  capture.join();
  process.join();
  drain_outbox();
  source_->Stop();
  PublishHeartbeat();
  const int64_t deadline = MonotonicNowNs() + static_cast<int64_t>(config_.delivery.drain_timeout_s * 1e9);
  while (!publisher_.AllSettled() && MonotonicNowNs() < deadline) publisher_.Poll(20, -1, handler);
  const DeliveryStats& d = publisher_.stats();
  const std::string why_stopped = !capture_error_.empty() ? capture_error_
                                  : stop_.load()          ? "stopped by signal"
                                                          : "source ended";
  result.exit_code = capture_error_.empty() ? 0 : 1;
  result.summary = "unit " + config_.unit_id + ": " + why_stopped + "; frames " + std::to_string(frames_captured_) +
                   " captured, " + std::to_string(frames_processed_) + " processed, " +
                   std::to_string(frames_dropped_ + source_->dropped_frames()) + " dropped; messages " +
                   std::to_string(d.messages_produced) + " produced, " + std::to_string(d.messages_dropped) +
                   " dropped, " + std::to_string(d.buffer_messages) + " unreceipted at exit; handshake failures " +
                   std::to_string(d.handshake_failures);
  publisher_.Close();
  return result;
}

}  // namespace

std::optional<double> ReadBoardTemperatureC() {
  std::ifstream in("/sys/class/thermal/thermal_zone0/temp");
  long millidegrees = 0;
  if (!(in >> millidegrees)) return std::nullopt;
  return static_cast<double>(millidegrees) / 1000.0;
}

UnitResult RunUnit(const EdgeConfig& config, const std::optional<CurveKeys>& keys, std::unique_ptr<FrameSource> source,
                   std::unique_ptr<FrameProcessor> processor, const std::atomic<bool>& stop) {
  Pipeline pipeline(config, std::move(source), std::move(processor), stop);
  return pipeline.Run(keys);
}

}  // namespace lightcap::edge
