#include "teleop/hal/canopen/sdo_client.hpp"

#include <cstdio>
#include <string>

#include "teleop/hal/canopen/errors.hpp"
#include "teleop/hal/canopen/pdo.hpp"

namespace teleop::hal::canopen {
namespace {

std::string where(std::string_view bus, NodeId node, std::uint16_t index, std::uint8_t sub) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "node %u object 0x%04X:%u on bus %.*s", node, index, sub,
                static_cast<int>(bus.size()), bus.data());
  return buf;
}

std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08X", v);
  return buf;
}

}  // namespace

void SimpleSdoPump::pump(TimeNs /*now_ns*/) {
  CanFrame frame{};
  while (channel_.receive(frame)) {
    if (client_ != nullptr) {
      (void)client_->offer(frame);
    }
  }
}

SdoClient::SdoClient(CanChannel& channel, Clock& clock, FramePump& pump,
                     std::chrono::milliseconds timeout, TimeNs poll_step_ns) noexcept
    : channel_(channel),
      clock_(clock),
      pump_(pump),
      timeout_(timeout),
      poll_step_ns_(poll_step_ns > 0 ? poll_step_ns : kDefaultPollStepNs) {}

bool SdoClient::offer(const CanFrame& frame) noexcept {
  if (!waiting_ || frame.extended || frame.id != cob::kSdoTx + node_) {
    return false;
  }
  const SdoMessage msg = decode_sdo(frame);
  // An abort always ends the transfer; other replies must name the same object.
  if (msg.kind != SdoMessage::Kind::kAbort &&
      (msg.index != request_.index || msg.sub != request_.sub)) {
    return false;
  }
  reply_ = msg;
  got_reply_ = true;
  waiting_ = false;
  return true;
}

SdoMessage SdoClient::transfer(NodeId node, const SdoMessage& request) {
  const std::string loc = where(channel_.name(), node, request.index, request.sub);
  const CanFrame frame = encode_sdo(cob::kSdoRx + node, request);
  node_ = node;
  request_ = request;
  got_reply_ = false;
  waiting_ = true;
  const SendStatus st = channel_.send(frame);
  if (st != SendStatus::kOk) {
    waiting_ = false;
    throw BusError("SDO request to " + loc + " could not be sent (" +
                   (st == SendStatus::kBusOff        ? std::string("bus-off")
                    : st == SendStatus::kTxQueueFull ? std::string("transmit queue full")
                                                     : std::string("send error")) +
                   "): check the cabling, termination and bitrate");
  }
  const TimeNs deadline =
      clock_.now_ns() + std::chrono::duration_cast<std::chrono::nanoseconds>(timeout_).count();
  pump_.pump(clock_.now_ns());
  while (!got_reply_) {
    const TimeNs now = clock_.now_ns();
    if (now >= deadline) {
      waiting_ = false;
      SdoMessage abort{};
      abort.kind = SdoMessage::Kind::kAbort;
      abort.index = request.index;
      abort.sub = request.sub;
      abort.value = sdo_abort::kTimeout;
      (void)channel_.send(encode_sdo(cob::kSdoRx + node, abort));
      throw SdoError(
          "SDO " +
              std::string(request.kind == SdoMessage::Kind::kUploadRequest ? "read" : "write") +
              " of " + loc + " timed out after " + std::to_string(timeout_.count()) +
              " ms: no reply (is the node powered, its id right, the bus connected?)",
          node, request.index, request.sub, sdo_abort::kTimeout);
    }
    // Sleep until a frame arrives (the reply, usually) or for one poll step at most, so the pump
    // still runs its timers; never spin: a wait that ends early without a frame sleeps the rest.
    const TimeNs until = now + poll_step_ns_ < deadline ? now + poll_step_ns_ : deadline;
    if (!channel_.wait_readable(std::chrono::nanoseconds(until - now)) && clock_.now_ns() < until) {
      clock_.sleep_until_ns(until);
    }
    pump_.pump(clock_.now_ns());
  }
  if (reply_.kind == SdoMessage::Kind::kAbort) {
    throw SdoError(
        "SDO " + std::string(request.kind == SdoMessage::Kind::kUploadRequest ? "read" : "write") +
            " of " + loc + " aborted by the node: " + hex32(reply_.value) + " " +
            sdo_abort_message(reply_.value),
        node, request.index, request.sub, reply_.value);
  }
  return reply_;
}

std::uint32_t SdoClient::upload(NodeId node, std::uint16_t index, std::uint8_t sub,
                                int expected_size) {
  SdoMessage req{};
  req.kind = SdoMessage::Kind::kUploadRequest;
  req.index = index;
  req.sub = sub;
  const SdoMessage reply = transfer(node, req);
  const std::string loc = where(channel_.name(), node, index, sub);
  if (reply.kind == SdoMessage::Kind::kSegmented) {
    throw SdoError("SDO read of " + loc +
                       ": the node answered with a segmented transfer; this master reads "
                       "objects of at most 4 bytes (expedited) only",
                   node, index, sub, sdo_abort::kBadCommand);
  }
  if (reply.kind != SdoMessage::Kind::kUploadReply) {
    throw SdoError("SDO read of " + loc + ": unexpected reply (command byte not an upload reply)",
                   node, index, sub, sdo_abort::kBadCommand);
  }
  if (expected_size != 0 && reply.size != 0 && reply.size != expected_size) {
    throw SdoError("SDO read of " + loc + ": the node sent " + std::to_string(reply.size) +
                       " bytes, expected " + std::to_string(expected_size) +
                       " (object type differs from CiA 402)",
                   node, index, sub, sdo_abort::kTypeMismatch);
  }
  return reply.value;
}

void SdoClient::download(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                         int size) {
  SdoMessage req{};
  req.kind = SdoMessage::Kind::kDownloadRequest;
  req.index = index;
  req.sub = sub;
  req.size = static_cast<std::uint8_t>(size);
  req.value = value;
  const SdoMessage reply = transfer(node, req);
  if (reply.kind != SdoMessage::Kind::kDownloadReply) {
    throw SdoError("SDO write of " + where(channel_.name(), node, index, sub) +
                       ": unexpected reply (command byte not 0x60)",
                   node, index, sub, sdo_abort::kBadCommand);
  }
}

std::int32_t SdoClient::upload_i32(NodeId node, std::uint16_t index, std::uint8_t sub) {
  return static_cast<std::int32_t>(upload(node, index, sub, 4));
}

std::int8_t SdoClient::upload_i8(NodeId node, std::uint16_t index, std::uint8_t sub) {
  return static_cast<std::int8_t>(sign_extend(upload(node, index, sub, 1), 8));
}

}  // namespace teleop::hal::canopen
