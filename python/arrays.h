// python/arrays.h: the module's input arrays. An argument is a numpy array of
// the documented shape, of any real dtype (float or integer; indices: any
// integer dtype), in any layout and byte order. A C-contiguous, aligned,
// native float32 (indices: uint32) array is read where it is, with no copy;
// anything else is converted by numpy first (np.require), indices after a
// range check (negative or beyond 32 bits: an error naming the array and the
// face). The library's Mesh and BakedMesh own std::vectors, so the module
// then copies each array once into them (copy_into).
#pragma once

#include <litbake/status.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace litbake_python {

namespace py = pybind11;

// Raised to Python as litbake.Error (registered by the module).
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Every litbake.Error is one line: control characters escaped (escape_controls, status.h).
[[noreturn]] inline void fail(const std::string& message) { throw Error(litbake::escape_controls(message)); }

inline std::string type_name(const py::handle& obj) {
  return py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>();
}

inline std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// The data of an (rows, cols) input array, as T: `array` keeps it alive
// (the caller's own array, or numpy's converted copy).
template <class T>
struct ArrayView {
  py::array array;
  const T* data = nullptr;
  std::size_t rows = 0;
  std::size_t size() const { return std::size_t(array.size()); }
};

// Indices of a signed or 64-bit dtype, widened to W (int64 or uint64)
// without loss: the first one outside [0, 2^32 - 1] fails with its face.
template <class W>
void check_index_range(const py::array& wide, const char* name, std::size_t cols) {
  const W* v = static_cast<const W*>(wide.data());
  for (std::size_t i = 0, n = std::size_t(wide.size()); i < n; ++i) {
    bool negative = false;
    if constexpr (std::is_signed_v<W>) negative = v[i] < 0;
    if (negative || std::uint64_t(v[i]) > 0xffffffffu)
      fail(std::string(name) + ": face " + std::to_string(i / cols) + " has vertex index " + std::to_string(v[i]) +
           ", outside 0 to 4294967295 (32-bit indices)");
  }
}

// `a` (shape and dtype kind checked) as a C-contiguous, aligned, native T
// array: itself where it is one, else numpy's conversion.
template <class T>
py::array as_native(const py::array& a, const char* name, std::size_t cols) {
  const int flags = a.flags();
  if (py::isinstance<py::array_t<T>>(a) && (flags & py::array::c_style) &&
      (flags & py::detail::npy_api::NPY_ARRAY_ALIGNED_))
    return a;
  py::module_ np = py::module_::import("numpy");
  if constexpr (std::is_same_v<T, std::uint32_t>) {
    // Any unsigned dtype of at most 32 bits fits; others are checked first.
    const char kind = a.dtype().kind();
    if (kind == 'i' || a.dtype().itemsize() > 4) {
      const py::array wide = np.attr("require")(a, kind == 'i' ? np.attr("int64") : np.attr("uint64"), "CA");
      if (kind == 'i') check_index_range<std::int64_t>(wide, name, cols);
      else check_index_range<std::uint64_t>(wide, name, cols);
      return np.attr("require")(wide, np.attr("uint32"), "CA");
    }
    return np.attr("require")(a, np.attr("uint32"), "CA");
  } else {
    return np.attr("require")(a, np.attr("float32"), "CA");
  }
}

// The array `obj` of shape (rows, cols) (cols == 0: 1-D; rows < 0: any
// number of rows) as T: float arrays take any float or integer dtype,
// index arrays any integer dtype.
template <class T>
ArrayView<T> view_of(const py::handle& obj, const char* name, py::ssize_t cols, py::ssize_t rows = -1) {
  static_assert(std::is_same_v<T, float> || std::is_same_v<T, std::uint32_t>);
  constexpr bool index = std::is_same_v<T, std::uint32_t>;
  const std::string want = cols ? "(n, " + std::to_string(cols) + ")" : std::string("(n,)");
  if (!py::isinstance<py::array>(obj))
    fail(std::string(name) + ": expected a numpy array of shape " + want + ", got " + type_name(obj));
  const auto a = py::reinterpret_borrow<py::array>(obj);
  const char kind = a.dtype().kind();
  if (!(kind == 'i' || kind == 'u' || (!index && kind == 'f')))
    fail(std::string(name) + ": expected " + (index ? "an integer dtype" : "a real dtype (float or integer)") +
         ", got " + py::str(a.dtype()).cast<std::string>());
  const bool shape_ok = cols ? a.ndim() == 2 && a.shape(1) == cols : a.ndim() == 1;
  if (!shape_ok) fail(std::string(name) + ": expected shape " + want + ", got " + shape_text(a));
  if (rows >= 0 && a.shape(0) != rows)
    fail(std::string(name) + ": expected " + std::to_string(rows) + " rows (one per vertex), got " +
         std::to_string(a.shape(0)));
  ArrayView<T> v;
  v.array = as_native<T>(a, name, cols ? std::size_t(cols) : 1);
  v.data = static_cast<const T*>(v.array.data());
  v.rows = std::size_t(a.shape(0));
  return v;
}

template <class T>
std::optional<ArrayView<T>> optional_view(const py::handle& obj, const char* name, py::ssize_t cols,
                                          py::ssize_t rows) {
  if (obj.is_none()) return std::nullopt;
  return view_of<T>(obj, name, cols, rows);
}

}  // namespace litbake_python
