#pragma once
// A cache-line aligned, uninitialised array. Uninitialised on purpose: the owner touches the
// memory first from the OpenMP threads that later work on it (first-touch page placement).
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>

namespace lbmix::lbm {

template <class T>
class AlignedBuffer {
public:
  AlignedBuffer() = default;
  explicit AlignedBuffer(std::size_t n) : size_(n) {
    if (n == 0)
      return;
    const std::size_t bytes = ((n * sizeof(T) + alignment - 1) / alignment) * alignment;
    data_.reset(static_cast<T*>(std::aligned_alloc(alignment, bytes)));
    if (!data_)
      throw std::bad_alloc();
  }
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  std::size_t size() const { return size_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

  static constexpr std::size_t alignment = 64;

private:
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  std::unique_ptr<T[], Free> data_;
  std::size_t size_ = 0;
};

} // namespace lbmix::lbm
