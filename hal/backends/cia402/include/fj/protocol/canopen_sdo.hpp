#pragma once
// CiA 301 SDO frames (expedited and segmented transfer; no block transfer): COB-IDs, command
// bytes and the encoders both ends use. constexpr, no heap. Every SDO frame is classic CAN,
// 11-bit id, DLC 8; multi-byte fields little-endian.
//
// Byte 0, client -> server (0x600 + node), ccs in bits 7-5:
//   1 initiate download: bits 3-2 n (bytes of byte 4-7 without data, if e and s), bit 1 e
//     (expedited), bit 0 s (size indicated: in bytes 4-7 when not expedited);
//   0 download segment: bit 4 toggle, bits 3-1 n (bytes of 1-7 without data), bit 0 c (last);
//   2 initiate upload; 3 upload segment: bit 4 toggle; 4 abort transfer.
// Byte 0, server -> client (0x580 + node), scs in bits 7-5:
//   3 initiate download response; 1 download segment response (bit 4 toggle);
//   2 initiate upload response (n, e, s as the initiate download request);
//   0 upload segment response (toggle, n, c as the download segment); 4 abort transfer.
// Initiate and abort frames carry the multiplexer (index bytes 1-2, sub-index byte 3); an abort
// carries its code (abort_code_name()) in bytes 4-7.
#include <cstddef>
#include <cstdint>

#include "fj/hal/can_frame.hpp"
#include "fj/protocol/byte_order.hpp"

namespace fj::protocol::canopen {

inline constexpr std::uint32_t kCobIdSdoServerToClientBase = 0x580;  // + node
inline constexpr std::uint32_t kCobIdSdoClientToServerBase = 0x600;  // + node
inline constexpr std::uint8_t kSdoDlc = 8;
inline constexpr std::size_t kSdoExpeditedMax = 4;  // bytes in an expedited transfer
inline constexpr std::size_t kSdoSegmentMax = 7;    // bytes in one segment

constexpr std::uint32_t cob_id_sdo_tx(std::uint8_t node) {  // server -> client
  return kCobIdSdoServerToClientBase | (node & 0x7Fu);
}
constexpr std::uint32_t cob_id_sdo_rx(std::uint8_t node) {  // client -> server
  return kCobIdSdoClientToServerBase | (node & 0x7Fu);
}

// Command specifiers (byte 0 bits 7-5).
namespace sdo_cs {
inline constexpr std::uint8_t kDownloadSegment = 0;   // ccs; scs 1 answers it
inline constexpr std::uint8_t kInitiateDownload = 1;  // ccs; scs 3 answers it
inline constexpr std::uint8_t kInitiateUpload = 2;    // ccs, and scs of its response
inline constexpr std::uint8_t kUploadSegment = 3;     // ccs; scs 0 answers it
inline constexpr std::uint8_t kAbort = 4;             // both directions
inline constexpr std::uint8_t kDownloadSegmentResponse = 1;
inline constexpr std::uint8_t kInitiateDownloadResponse = 3;
inline constexpr std::uint8_t kUploadSegmentResponse = 0;
}  // namespace sdo_cs

constexpr std::uint8_t sdo_command_specifier(std::uint8_t byte0) {
  return static_cast<std::uint8_t>(byte0 >> 5);
}
constexpr std::uint8_t sdo_toggle(std::uint8_t byte0) {
  return static_cast<std::uint8_t>((byte0 >> 4) & 1u);
}

namespace detail {
constexpr hal::CanFrame sdo_frame(std::uint32_t id, std::uint8_t byte0) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = kSdoDlc;
  f.data[0] = byte0;
  return f;
}
constexpr void put_multiplexer(hal::CanFrame& f, std::uint16_t index, std::uint8_t sub) {
  put_u16_le<1>(f.data, index);
  f.data[3] = sub;
}
}  // namespace detail

constexpr std::uint16_t sdo_index(const hal::CanFrame& f) { return get_u16_le<1>(f.data); }
constexpr std::uint8_t sdo_subindex(const hal::CanFrame& f) { return f.data[3]; }
constexpr std::uint32_t sdo_data_u32(const hal::CanFrame& f) { return get_u32_le<4>(f.data); }

// An SDO frame as both ends accept it: 11-bit data frame (not RTR, error, FD), DLC 8.
constexpr bool is_sdo_frame_shape(const hal::CanFrame& f) {
  return !f.is_error() && !f.is_extended() && !f.is_rtr() && !f.is_fd() &&
         (f.flags & hal::kCanFlagBrs) == 0 && f.dlc == kSdoDlc;
}

// ---- client -> server ------------------------------------------------------------------------

// Expedited download of `n` (1..4) bytes of data. Precondition: 1 <= n <= 4.
constexpr hal::CanFrame encode_sdo_download_expedited(std::uint8_t node, std::uint16_t index,
                                                      std::uint8_t sub, const std::uint8_t* data,
                                                      std::size_t n) {
  const auto unused = static_cast<unsigned>(kSdoExpeditedMax - n);
  hal::CanFrame f = detail::sdo_frame(
      cob_id_sdo_rx(node),
      static_cast<std::uint8_t>(sdo_cs::kInitiateDownload << 5 | unused << 2 | 0x3u));
  detail::put_multiplexer(f, index, sub);
  for (std::size_t i = 0; i < n; ++i) f.data[4 + i] = data[i];
  return f;
}
// Segmented download: size indicated, in bytes 4-7.
constexpr hal::CanFrame encode_sdo_download_initiate(std::uint8_t node, std::uint16_t index,
                                                     std::uint8_t sub, std::uint32_t size) {
  hal::CanFrame f =
      detail::sdo_frame(cob_id_sdo_rx(node), static_cast<std::uint8_t>(sdo_cs::kInitiateDownload << 5 | 0x1u));
  detail::put_multiplexer(f, index, sub);
  put_u32_le<4>(f.data, size);
  return f;
}
// Precondition: 1 <= n <= 7 (a segment with no data is legal but never sent here).
constexpr hal::CanFrame encode_sdo_download_segment(std::uint8_t node, std::uint8_t toggle,
                                                    const std::uint8_t* data, std::size_t n,
                                                    bool last) {
  const auto unused = static_cast<unsigned>(kSdoSegmentMax - n);
  hal::CanFrame f = detail::sdo_frame(
      cob_id_sdo_rx(node), static_cast<std::uint8_t>(sdo_cs::kDownloadSegment << 5 | (toggle & 1u) << 4 |
                                                     unused << 1 | (last ? 1u : 0u)));
  for (std::size_t i = 0; i < n; ++i) f.data[1 + i] = data[i];
  return f;
}
constexpr hal::CanFrame encode_sdo_upload_initiate(std::uint8_t node, std::uint16_t index,
                                                   std::uint8_t sub) {
  hal::CanFrame f = detail::sdo_frame(cob_id_sdo_rx(node), sdo_cs::kInitiateUpload << 5);
  detail::put_multiplexer(f, index, sub);
  return f;
}
constexpr hal::CanFrame encode_sdo_upload_segment(std::uint8_t node, std::uint8_t toggle) {
  return detail::sdo_frame(cob_id_sdo_rx(node),
                           static_cast<std::uint8_t>(sdo_cs::kUploadSegment << 5 | (toggle & 1u) << 4));
}
// `to_server` picks the direction (COB-ID 0x600 + node, else 0x580 + node).
constexpr hal::CanFrame encode_sdo_abort(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                                         std::uint32_t code, bool to_server) {
  hal::CanFrame f = detail::sdo_frame(to_server ? cob_id_sdo_rx(node) : cob_id_sdo_tx(node),
                                      sdo_cs::kAbort << 5);
  detail::put_multiplexer(f, index, sub);
  put_u32_le<4>(f.data, code);
  return f;
}

// ---- server -> client (for servers and scripted test servers) --------------------------------

constexpr hal::CanFrame encode_sdo_download_response(std::uint8_t node, std::uint16_t index,
                                                     std::uint8_t sub) {
  hal::CanFrame f = detail::sdo_frame(cob_id_sdo_tx(node), sdo_cs::kInitiateDownloadResponse << 5);
  detail::put_multiplexer(f, index, sub);
  return f;
}
constexpr hal::CanFrame encode_sdo_download_segment_response(std::uint8_t node, std::uint8_t toggle) {
  return detail::sdo_frame(cob_id_sdo_tx(node),
                           static_cast<std::uint8_t>(sdo_cs::kDownloadSegmentResponse << 5 | (toggle & 1u) << 4));
}
// Precondition: 1 <= n <= 4.
constexpr hal::CanFrame encode_sdo_upload_expedited_response(std::uint8_t node, std::uint16_t index,
                                                             std::uint8_t sub, const std::uint8_t* data,
                                                             std::size_t n) {
  const auto unused = static_cast<unsigned>(kSdoExpeditedMax - n);
  hal::CanFrame f = detail::sdo_frame(
      cob_id_sdo_tx(node), static_cast<std::uint8_t>(sdo_cs::kInitiateUpload << 5 | unused << 2 | 0x3u));
  detail::put_multiplexer(f, index, sub);
  for (std::size_t i = 0; i < n; ++i) f.data[4 + i] = data[i];
  return f;
}
constexpr hal::CanFrame encode_sdo_upload_initiate_response(std::uint8_t node, std::uint16_t index,
                                                            std::uint8_t sub, std::uint32_t size) {
  hal::CanFrame f =
      detail::sdo_frame(cob_id_sdo_tx(node), static_cast<std::uint8_t>(sdo_cs::kInitiateUpload << 5 | 0x1u));
  detail::put_multiplexer(f, index, sub);
  put_u32_le<4>(f.data, size);
  return f;
}
// Precondition: n <= 7.
constexpr hal::CanFrame encode_sdo_upload_segment_response(std::uint8_t node, std::uint8_t toggle,
                                                           const std::uint8_t* data, std::size_t n,
                                                           bool last) {
  const auto unused = static_cast<unsigned>(kSdoSegmentMax - n);
  hal::CanFrame f = detail::sdo_frame(
      cob_id_sdo_tx(node), static_cast<std::uint8_t>(sdo_cs::kUploadSegmentResponse << 5 |
                                                     (toggle & 1u) << 4 | unused << 1 | (last ? 1u : 0u)));
  for (std::size_t i = 0; i < n; ++i) f.data[1 + i] = data[i];
  return f;
}

}  // namespace fj::protocol::canopen
