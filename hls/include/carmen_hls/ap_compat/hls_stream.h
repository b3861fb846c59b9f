// carmen_hls ap_compat: hls::stream<T>, the C-simulation model of the Vitis HLS FIFO stream
// (vendor spelling). Written from the documented behaviour (UG1399 "HLS Stream Library"); no
// vendor code. Kernel code includes carmen_hls/types.h instead of this file.
//
// An unbounded FIFO: full() is always false (the DEPTH argument, as in the vendor's C
// simulation, does not bound it), write() never blocks. Reading an empty stream is an error in
// C simulation (a hardware read would hang): it prints a message naming the stream and aborts.
// Streams are not copyable (pass them by reference, as the vendor requires).
#ifndef CARMEN_HLS_AP_COMPAT_HLS_STREAM_H_
#define CARMEN_HLS_AP_COMPAT_HLS_STREAM_H_

#if defined(X_HLS_STREAM_SIM_H) || defined(X_HLS_STREAM_H)
#error \
    "carmen_hls ap_compat: the vendor hls_stream.h is already included; use one set (carmen_hls/types.h chooses)"
#endif

#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <string>
#include <utility>

namespace hls {

/// \tparam T      element type
/// \tparam DEPTH  FIFO depth for synthesis (ignored in C simulation, as the vendor's)
template <typename T, int DEPTH = 0>
class stream {
 public:
  stream() : name_("hls::stream") {}
  explicit stream(const char* name) : name_(name != nullptr ? name : "hls::stream") {}
  explicit stream(const std::string& name) : name_(name) {}
  stream(const stream&) = delete;
  stream& operator=(const stream&) = delete;

  bool empty() const { return fifo_.empty(); }
  bool full() const { return false; }
  std::size_t size() const { return fifo_.size(); }
  /// Compat-only extension (tests only): the stream's name.
  const std::string& carmen_name() const { return name_; }

  void write(const T& value) { fifo_.push_back(value); }
  bool write_nb(const T& value) {
    write(value);
    return true;
  }
  void operator<<(const T& value) { write(value); }

  T read() {
    if (fifo_.empty()) read_while_empty();
    T value = std::move(fifo_.front());
    fifo_.pop_front();
    return value;
  }
  void read(T& value) { value = read(); }
  bool read_nb(T& value) {
    if (fifo_.empty()) return false;
    value = read();
    return true;
  }
  void operator>>(T& value) { value = read(); }

 private:
  [[noreturn]] void read_while_empty() const {
    std::fprintf(stderr,
                 "ERROR [HLS SIM]: hls::stream '%s' is read while empty, which would hang the "
                 "hardware (C simulation aborts)\n",
                 name_.c_str());
    std::fflush(stderr);
    std::abort();
  }

  std::deque<T> fifo_;
  std::string name_;
};

}  // namespace hls

#endif  // CARMEN_HLS_AP_COMPAT_HLS_STREAM_H_
