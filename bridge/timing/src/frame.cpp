// SPDX-License-Identifier: MIT
#include "halemu/bridge/frame.hpp"

#include <cstdio>
#include <cstdlib>

namespace halemu::bridge {
namespace {

constexpr uint32_t kStandardMask = 0x7FF;
constexpr uint32_t kExtendedMask = 0x1FFFFFFF;
constexpr uint32_t kCanErrFlag = 0x20000000U;  // SocketCAN's CAN_ERR_FLAG in candump output
constexpr uint32_t kCanEffFlag = 0x80000000U;

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

bool IsValidLength(bool fd, uint8_t len) {
  if (len <= 8) return true;
  if (!fd) return false;
  return len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64;
}

std::string ValidateFrame(const Frame& frame) {
  const bool fd = frame.IsFd();
  if (frame.IsError()) {
    if (frame.id > kExtendedMask) return "frame.id: error class bits must fit 29 bits";
    if (frame.len != 8) return "frame.len: error frames carry 8 bytes";
    return "";
  }
  if (frame.IsExtended() ? frame.id > kExtendedMask : frame.id > kStandardMask) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "frame.id: 0x%X exceeds the %s identifier range 0..0x%X",
                  frame.id, frame.IsExtended() ? "29-bit" : "11-bit",
                  frame.IsExtended() ? kExtendedMask : kStandardMask);
    return buf;
  }
  if (!IsValidLength(fd, frame.len)) {
    return std::string("frame.len: ") + std::to_string(frame.len) + " is not a valid " +
           (fd ? "CAN FD length (0..8, 12, 16, 20, 24, 32, 48, 64)" : "classic length (0..8)");
  }
  if (!fd && (frame.flags & (kFrameBrs | kFrameEsi)) != 0) {
    return "frame.flags: BRS/ESI are CAN FD flags, set on a classic frame";
  }
  if (fd && (frame.flags & kFrameRemote) != 0) return "frame.flags: CAN FD has no remote frames";
  return "";
}

namespace {

// upper-case hex digits of the low `digits` nibbles of v, most significant first
char* PutHex(char* out, uint32_t v, int digits) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  for (int i = digits - 1; i >= 0; --i) out[digits - 1 - i] = kHex[(v >> (4 * i)) & 0xFU];
  return out + digits;
}

// the frame part of a candump line into out (room for 8 + 3 + 2 * kFdMaxLen); returns end
char* PutCandump(const Frame& frame, char* out) {
  // identifier: 3 hex digits (standard) or 8 (extended, error frames with CAN_ERR_FLAG)
  if (frame.IsError()) {
    out = PutHex(out, frame.id | kCanErrFlag, 8);
  } else if (frame.IsExtended()) {
    out = PutHex(out, frame.id, 8);
  } else {
    out = PutHex(out, frame.id, 3);
  }
  *out++ = '#';
  if (frame.IsFd()) {
    const int fd_flags =
        ((frame.flags & kFrameBrs) != 0 ? 1 : 0) | ((frame.flags & kFrameEsi) != 0 ? 2 : 0);
    *out++ = '#';
    out = PutHex(out, static_cast<uint32_t>(fd_flags), 1);
  } else if ((frame.flags & kFrameRemote) != 0) {
    *out++ = 'R';
    return out;
  }
  const uint8_t len = frame.len > kFdMaxLen ? kFdMaxLen : frame.len;
  for (uint8_t i = 0; i < len; ++i) out = PutHex(out, frame.data[i], 2);
  return out;
}

// decimal digits of v (at least min_digits, zero-padded)
char* PutDecimal(char* out, unsigned long long v, int min_digits) {
  char tmp[24];
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + v % 10U);
    v /= 10U;
  } while (v != 0U);
  while (n < min_digits) tmp[n++] = '0';
  while (n > 0) *out++ = tmp[--n];
  return out;
}

}  // namespace

std::string FormatCandump(const Frame& frame) {
  char buf[8 + 3 + 2 * kFdMaxLen + 8];
  const char* end = PutCandump(frame, buf);
  return std::string(buf, static_cast<size_t>(end - buf));
}

std::string FormatCandumpLine(const Frame& frame, const std::string& iface) {
  // "(SECONDS.MICROS) IFACE FRAME", built in one buffer (a lockstep run writes ~17 a period)
  char head[48];
  char* p = head;
  *p++ = '(';
  p = PutDecimal(p, frame.t_us / 1000000U, 1);
  *p++ = '.';
  p = PutDecimal(p, frame.t_us % 1000000U, 6);
  *p++ = ')';
  *p++ = ' ';
  char body[8 + 3 + 2 * kFdMaxLen + 8];
  const char* body_end = PutCandump(frame, body);
  std::string line;
  line.reserve(static_cast<size_t>(p - head) + iface.size() + 1 +
               static_cast<size_t>(body_end - body));
  line.append(head, static_cast<size_t>(p - head));
  line.append(iface);
  line.push_back(' ');
  line.append(body, static_cast<size_t>(body_end - body));
  return line;
}

bool ParseCandump(const std::string& text, Frame* frame, std::string* error) {
  *frame = Frame{};
  std::string s = text;
  // a full candump -l line: "(sec.usec) iface FRAME"
  if (!s.empty() && s[0] == '(') {
    const size_t close = s.find(')');
    const size_t dot = s.find('.');
    if (close == std::string::npos || dot == std::string::npos || dot > close) {
      *error = "candump line: time stamp '(seconds.microseconds)' expected";
      return false;
    }
    const unsigned long long sec = std::strtoull(s.c_str() + 1, nullptr, 10);
    const unsigned long long usec = std::strtoull(s.c_str() + dot + 1, nullptr, 10);
    frame->t_us = sec * 1000000ULL + usec;
    const size_t space = s.find(' ', close + 2);
    if (space == std::string::npos) {
      *error = "candump line: interface name and frame expected after the time stamp";
      return false;
    }
    s = s.substr(space + 1);
  }
  const size_t hash = s.find('#');
  if (hash != 3 && hash != 8) {
    *error = "candump frame: 3 (standard) or 8 (extended) hex digits before '#' expected";
    return false;
  }
  uint32_t id = 0;
  for (size_t i = 0; i < hash; ++i) {
    const int v = HexValue(s[i]);
    if (v < 0) {
      *error = "candump frame: identifier is not hexadecimal";
      return false;
    }
    id = (id << 4) | static_cast<uint32_t>(v);
  }
  size_t pos = hash + 1;
  if (hash == 8) {
    if ((id & kCanErrFlag) != 0) {
      frame->flags |= kFrameError;
    } else {
      frame->flags |= kFrameExtended;
    }
    id &= ~(kCanErrFlag | kCanEffFlag);
  }
  frame->id = id;
  if (pos < s.size() && s[pos] == '#') {
    // FD: one hex digit of flags follows
    if (pos + 1 >= s.size() || HexValue(s[pos + 1]) < 0) {
      *error = "candump frame: FD flags digit expected after '##'";
      return false;
    }
    const int fd_flags = HexValue(s[pos + 1]);
    frame->flags |= kFrameFd;
    if ((fd_flags & 1) != 0) frame->flags |= kFrameBrs;
    if ((fd_flags & 2) != 0) frame->flags |= kFrameEsi;
    pos += 2;
  } else if (pos < s.size() && (s[pos] == 'R' || s[pos] == 'r')) {
    frame->flags |= kFrameRemote;
    return true;
  }
  const size_t digits = s.size() - pos;
  if (digits % 2 != 0 || digits / 2 > kFdMaxLen) {
    *error = "candump frame: payload must be an even number of hex digits, at most 64 bytes";
    return false;
  }
  for (size_t i = 0; i < digits / 2; ++i) {
    const int hi = HexValue(s[pos + 2 * i]);
    const int lo = HexValue(s[pos + 2 * i + 1]);
    if (hi < 0 || lo < 0) {
      *error = "candump frame: payload is not hexadecimal";
      return false;
    }
    frame->data[i] = static_cast<uint8_t>(hi * 16 + lo);
  }
  frame->len = static_cast<uint8_t>(digits / 2);
  if (!IsValidLength(frame->IsFd(), frame->len)) {
    *error = "candump frame: " + std::to_string(frame->len) + " bytes is not a valid length";
    return false;
  }
  return true;
}

}  // namespace halemu::bridge
