// The TensorFlow-formulation GRU step, forward and backward, on feature-major
// (features x batch) tensors: the two matrix products through ATen, everything between
// them in one fused pass per product, split over the CPU's threads.
//
// motionlab/models/native.py builds this file and says why it exists; the Python
// reference it agrees with (to float rounding: sigmoid and tanh are evaluated here by
// their own polynomials) is motionlab/models/fused/step.py, checked by tests/models/test_native.py.
#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/library.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <tuple>
#include <type_traits>

namespace {

using at::Tensor;

// --- elementwise building blocks, written so that the compiler vectorises them ----------

// Several instruction-set versions of each fused pass, chosen when the library loads:
// the build stays portable however the machine that compiled it differs from the one
// running it.
#if defined(__GNUC__) && __GNUC__ >= 12 && !defined(__clang__) && defined(__x86_64__) && \
    defined(__GLIBC__)
#define MOTIONLAB_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define MOTIONLAB_CLONES
#endif
// The batch loops' pointers never alias (each pass writes tensors it does not read, or
// updates one in place element by element): vectorise them without runtime overlap
// checks (needs -fopenmp or -fopenmp-simd).
#define MOTIONLAB_SIMD _Pragma("omp simd")

// Plain branch-free arithmetic (selects, no calls) so that each loop over the batch
// below becomes vector instructions.
template <typename To, typename From>
inline To bits_as(From from) {  // std::bit_cast, which needs C++20
  static_assert(sizeof(To) == sizeof(From));
  To to;
  std::memcpy(&to, &from, sizeof to);
  return to;
}

inline float clamp(float x, float lo, float hi) {
  x = x < lo ? lo : x;
  return x > hi ? hi : x;
}

inline float exp_approx(float x) {
  // exp(x) = 2^n exp(r), |r| <= ln2 / 2, with the Cephes expf polynomial (about 1 ulp)
  x = clamp(x, -87.0f, 88.0f);
  const float shifter = 12582912.0f;  // 1.5 * 2^23: adding it rounds to an integer
  const float n = (x * 1.44269504088896341f + shifter) - shifter;
  const float r = (x - n * 0.693359375f) + n * 2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const float e = p * r * r + r + 1.0f;
  const int32_t bits = (static_cast<int32_t>(n) + 127) << 23;
  return e * bits_as<float>(bits);
}

inline float sigmoid_approx(float x) { return 1.0f / (1.0f + exp_approx(-x)); }

inline float tanh_approx(float x) {
  // Cephes tanhf: an odd polynomial near 0 (where 1 - 2/(e^2x + 1) would cancel), else exp
  const float a = clamp(x < 0.0f ? -x : x, 0.0f, 20.0f);
  const float z = x * x;
  float p = -5.70498872745e-3f;
  p = p * z + 2.06390887954e-2f;
  p = p * z - 5.37397155531e-2f;
  p = p * z + 1.33314422036e-1f;
  p = p * z - 3.33332819422e-1f;
  const float small = p * z * x + x;
  const float large = 1.0f - 2.0f / (exp_approx(2.0f * a) + 1.0f);
  return a < 0.625f ? small : (x < 0.0f ? -large : large);
}

// Storage types: float, or bfloat16 as its bits (round to nearest even, as ATen casts).
inline float load(float v) { return v; }
inline float load(uint16_t v) { return bits_as<float>(static_cast<uint32_t>(v) << 16); }
inline void store(float& out, float v) { out = v; }
inline void store(uint16_t& out, float v) {
  const uint32_t bits = bits_as<uint32_t>(v);
  const uint32_t rounded = (bits + 0x7FFFu + ((bits >> 16) & 1u)) >> 16;
  const uint32_t nan = 0u - static_cast<uint32_t>((bits & 0x7FFFFFFFu) > 0x7F800000u);
  out = static_cast<uint16_t>((rounded & ~nan) | (0x7FC0u & nan));
}

// A (rows, batch) matrix whose rows are contiguous, `stride` elements apart.
template <typename T>
struct Rows {
  T* data;
  int64_t stride;
  T* operator[](int64_t i) const { return data + i * stride; }
};

bool has_unit_stride_rows(const Tensor& t) {
  return t.dim() == 2 && (t.stride(1) == 1 || t.size(1) == 1);
}

template <typename T>
Rows<T> rows_of(const Tensor& t) {
  TORCH_CHECK(has_unit_stride_rows(t), "tf_gru: expected a 2-D tensor with contiguous rows");
  return {reinterpret_cast<T*>(t.data_ptr()), t.stride(0)};
}

template <typename T>
Rows<T> rows_of(const Tensor& t, int64_t first_row) {
  Rows<T> r = rows_of<T>(t);
  r.data += first_row * r.stride;
  return r;
}

// A second thread pays off from about 4K elements of a pass (batch 16: 256 rows); one
// window's step (batch 1) stays on one thread.
constexpr int64_t kGrainElements = 4096;

// --- the fused passes; c_t is the products' storage type (float or bf16 bits) ------------

// [r; u] = sigmoid(product + p_g); reset_state_c = r * h (cast)
template <typename c_t>
MOTIONLAB_CLONES void gates_pass(int64_t begin, int64_t end, int64_t h, int64_t batch,
                                 Rows<const c_t> product, Rows<const float> proj,
                                 Rows<const float> state, Rows<float> gates,
                                 Rows<c_t> reset_state_c) {
  for (int64_t i = begin; i < end; ++i) {
    const c_t* pr = product[i];
    const c_t* pu = product[h + i];
    const float* qr = proj[i];
    const float* qu = proj[h + i];
    const float* s = state[i];
    float* r = gates[i];
    float* u = gates[h + i];
    c_t* rs = reset_state_c[i];
    MOTIONLAB_SIMD
    for (int64_t b = 0; b < batch; ++b) {
      r[b] = sigmoid_approx(load(pr[b]) + qr[b]);
      u[b] = sigmoid_approx(load(pu[b]) + qu[b]);
      store(rs[b], r[b] * s[b]);
    }
  }
}

// c = tanh(product + p_c); h' = c + u * (h - c), also cast into the next step's
// product input when there is one (saving a pass over h' there)
template <typename c_t>
MOTIONLAB_CLONES void candidate_pass(int64_t begin, int64_t end, int64_t batch,
                                     Rows<const c_t> product, Rows<const float> proj,
                                     Rows<const float> state, Rows<const float> update,
                                     Rows<float> cand, Rows<float> new_state,
                                     Rows<c_t> next_state_c) {
  const bool next = next_state_c.data != nullptr;
  for (int64_t i = begin; i < end; ++i) {
    const c_t* p = product[i];
    const float* q = proj[i];
    const float* s = state[i];
    const float* u = update[i];
    float* c = cand[i];
    float* out = new_state[i];
    c_t* out_c = next ? next_state_c[i] : nullptr;
    MOTIONLAB_SIMD
    for (int64_t b = 0; b < batch; ++b) {
      const float cb = tanh_approx(load(p[b]) + q[b]);
      c[b] = cb;
      const float hb = cb + u[b] * (s[b] - cb);
      out[b] = hb;
      if (next) store(out_c[b], hb);
    }
  }
}

// From d h': d h (direct part), d p_c = tanh'(d h' (1 - u)), d p_u = sigmoid'(d h' (h - c))
template <typename c_t>
MOTIONLAB_CLONES void output_grad_pass(int64_t begin, int64_t end, int64_t h, int64_t batch,
                                       Rows<const float> d_new, Rows<const float> state,
                                       Rows<const float> gates, Rows<const float> cand,
                                       Rows<float> d_state, Rows<float> d_proj,
                                       Rows<c_t> d_gates_c, Rows<c_t> d_cand_c) {
  for (int64_t i = begin; i < end; ++i) {
    const float* dn = d_new[i];
    const float* s = state[i];
    const float* u = gates[h + i];
    const float* c = cand[i];
    float* ds = d_state[i];
    float* du = d_proj[h + i];
    float* dc = d_proj[2 * h + i];
    c_t* du_c = d_gates_c[h + i];
    c_t* dc_c = d_cand_c[i];
    MOTIONLAB_SIMD
    for (int64_t b = 0; b < batch; ++b) {
      const float direct = dn[b] * u[b];
      ds[b] = direct;
      const float dcb = (dn[b] - direct) * (1.0f - c[b] * c[b]);
      dc[b] = dcb;
      store(dc_c[b], dcb);
      const float dub = (dn[b] * (s[b] - c[b])) * (1.0f - u[b]) * u[b];
      du[b] = dub;
      store(du_c[b], dub);
    }
  }
}

// From d(r*h): d p_r = sigmoid'(d(r*h) h), and d h += d(r*h) r
template <typename c_t>
MOTIONLAB_CLONES void reset_grad_pass(int64_t begin, int64_t end, int64_t batch,
                                      Rows<const c_t> d_reset_state, Rows<const float> state,
                                      Rows<const float> reset, Rows<float> d_state,
                                      Rows<float> d_reset, Rows<c_t> d_reset_c) {
  for (int64_t i = begin; i < end; ++i) {
    const c_t* g = d_reset_state[i];
    const float* s = state[i];
    const float* r = reset[i];
    float* ds = d_state[i];
    float* dr = d_reset[i];
    c_t* dr_c = d_reset_c[i];
    MOTIONLAB_SIMD
    for (int64_t b = 0; b < batch; ++b) {
      const float grad = load(g[b]);
      const float drb = (grad * s[b]) * (1.0f - r[b]) * r[b];
      dr[b] = drb;
      store(dr_c[b], drb);
      ds[b] = ds[b] + grad * r[b];
    }
  }
}

template <typename c_t>
MOTIONLAB_CLONES void accumulate_pass(int64_t begin, int64_t end, int64_t batch,
                                      Rows<const c_t> product, Rows<float> d_state) {
  for (int64_t i = begin; i < end; ++i) {
    const c_t* p = product[i];
    float* ds = d_state[i];
    MOTIONLAB_SIMD
    for (int64_t b = 0; b < batch; ++b) ds[b] = ds[b] + load(p[b]);
  }
}

template <typename F>
void over_rows(int64_t rows, int64_t batch, const F& pass) {
  at::parallel_for(0, rows, std::max<int64_t>(1, kGrainElements / std::max<int64_t>(batch, 1)),
                   pass);
}

// --- one step, into the caller's tensors ---------------------------------------------------
// All tensors feature-major (features, B) with contiguous rows, slices of per-sequence
// buffers allowed; c_t is the weights' storage type.

// state_c must already hold the state, cast (the previous step writes it); next_state_c,
// if defined, receives the new state, cast, for the step after.
template <typename c_t>
void forward_step(const Tensor& proj, const Tensor& state, const Tensor& gate_weight,
                  const Tensor& candidate_weight, const Tensor& state_c,
                  const Tensor& reset_state_c, const Tensor& gates, const Tensor& cand,
                  const Tensor& new_state, const Tensor& next_state_c) {
  const int64_t h = state.size(0), batch = state.size(1);
  const Tensor gate_product = at::mm(gate_weight, state_c);
  over_rows(h, batch, [&](int64_t begin, int64_t end) {
    gates_pass<c_t>(begin, end, h, batch, rows_of<const c_t>(gate_product),
                    rows_of<const float>(proj), rows_of<const float>(state),
                    rows_of<float>(gates), rows_of<c_t>(reset_state_c));
  });
  const Tensor candidate_product = at::mm(candidate_weight, reset_state_c);
  const Rows<c_t> next = next_state_c.defined() ? rows_of<c_t>(next_state_c) : Rows<c_t>{};
  over_rows(h, batch, [&](int64_t begin, int64_t end) {
    candidate_pass<c_t>(begin, end, batch, rows_of<const c_t>(candidate_product),
                        rows_of<const float>(proj, 2 * h), rows_of<const float>(state),
                        rows_of<const float>(gates, h), rows_of<float>(cand),
                        rows_of<float>(new_state), next);
  });
}

// Returns the state's gradient (undefined unless state_grad).
template <typename c_t>
Tensor backward_step(const Tensor& d_new, const Tensor& state, const Tensor& gates,
                     const Tensor& cand, const Tensor& gate_weight_t,
                     const Tensor& candidate_weight_t, const Tensor& d_projected,
                     const Tensor& d_gates_c, const Tensor& d_cand_c, bool state_grad) {
  const int64_t h = state.size(0), batch = state.size(1);
  Tensor d_state = at::empty({h, batch}, state.options());
  over_rows(h, batch, [&](int64_t begin, int64_t end) {
    output_grad_pass<c_t>(begin, end, h, batch, rows_of<const float>(d_new),
                          rows_of<const float>(state), rows_of<const float>(gates),
                          rows_of<const float>(cand), rows_of<float>(d_state),
                          rows_of<float>(d_projected), rows_of<c_t>(d_gates_c),
                          rows_of<c_t>(d_cand_c));
  });
  const Tensor d_reset_state = at::mm(candidate_weight_t, d_cand_c);
  over_rows(h, batch, [&](int64_t begin, int64_t end) {
    reset_grad_pass<c_t>(begin, end, batch, rows_of<const c_t>(d_reset_state),
                         rows_of<const float>(state), rows_of<const float>(gates),
                         rows_of<float>(d_state), rows_of<float>(d_projected),
                         rows_of<c_t>(d_gates_c));
  });
  if (!state_grad) return Tensor();
  if constexpr (std::is_same_v<c_t, float>) {
    d_state.addmm_(gate_weight_t, d_gates_c);
  } else {
    const Tensor product = at::mm(gate_weight_t, d_gates_c);
    over_rows(h, batch, [&](int64_t begin, int64_t end) {
      accumulate_pass<c_t>(begin, end, batch, rows_of<const c_t>(product),
                           rows_of<float>(d_state));
    });
  }
  return d_state;
}

Tensor with_rows(const Tensor& t) { return has_unit_stride_rows(t) ? t : t.contiguous(); }

// The ops are public (torch.ops.motionlab), and their passes write through raw pointers:
// every tensor's dtype, sizes and row layout are checked before anything is written.
// `rows`: the passes index it by row, so its last dimension must be contiguous (tensors
// only read by ATen calls may have any strides).
void expect(const Tensor& t, at::ScalarType dtype, at::IntArrayRef sizes, const char* name,
            const char* op, bool rows = true) {
  TORCH_CHECK(t.defined(), op, ": ", name, " is undefined");
  TORCH_CHECK(t.scalar_type() == dtype && t.sizes() == sizes, op, ": ", name, " must be ",
              dtype, " of shape ", sizes, ", got ", t.scalar_type(), " of shape ", t.sizes());
  TORCH_CHECK(!rows || t.dim() == 0 || t.size(-1) == 1 || t.stride(-1) == 1, op, ": ", name,
              " must have contiguous rows");
}

// The products' storage type: the weights' (float32 or bfloat16); the state is float32.
at::ScalarType product_type(const Tensor& state, const Tensor& weight, const char* op) {
  TORCH_CHECK(state.scalar_type() == at::kFloat, op, ": the state must be float32");
  TORCH_CHECK(weight.scalar_type() == at::kFloat || weight.scalar_type() == at::kBFloat16, op,
              ": the weights must be float32 or bfloat16");
  return weight.scalar_type();
}

template <typename F>
auto by_weight_type(const Tensor& weight, const F& f) {
  if (weight.scalar_type() == at::kBFloat16) return f(uint16_t{});
  return f(float{});
}

// --- the ops --------------------------------------------------------------------------------

// h' = u*h + (1-u)*c, c = tanh(W_c (r*h) + p_c), [r; u] = sigmoid(W_g h + p_g), for
// projected (3H, B) and state (H, B). Writes the two products' inputs, cast to the
// weights' dtype, into state_c and reset_state_c (the caller keeps them for the weight
// gradients); returns the new state and what the backward needs: gates [r; u] and c.
std::tuple<Tensor, Tensor, Tensor> tf_gru_forward(const Tensor& projected, const Tensor& state,
                                                  const Tensor& gate_weight,
                                                  const Tensor& candidate_weight,
                                                  Tensor state_c, Tensor reset_state_c) {
  const char* op = "tf_gru_forward";
  const auto c = product_type(state, gate_weight, op);
  TORCH_CHECK(state.dim() == 2, op, ": the state must be (H, B)");
  const Tensor s = state.contiguous();
  const int64_t h = s.size(0), batch = s.size(1);
  expect(projected, at::kFloat, {3 * h, batch}, "projected", op, false);
  expect(gate_weight, c, {2 * h, h}, "gate_weight", op, false);
  expect(candidate_weight, c, {h, h}, "candidate_weight", op, false);
  expect(state_c, c, {h, batch}, "state_c", op);
  expect(reset_state_c, c, {h, batch}, "reset_state_c", op);
  Tensor gates = at::empty({2 * h, batch}, s.options());
  Tensor cand = at::empty_like(s), new_state = at::empty_like(s);
  by_weight_type(gate_weight, [&](auto c) {
    state_c.copy_(s);
    forward_step<decltype(c)>(with_rows(projected), s, gate_weight, candidate_weight, state_c,
                              reset_state_c, gates, cand, new_state, Tensor());
  });
  return {new_state, gates, cand};
}

// The chain rule of tf_gru_forward. Writes the gradient of `projected` into d_projected
// (3H, B) and the products' output gradients, in the weights' dtype, into d_gates_c and
// d_cand_c; returns the state's gradient (undefined unless state_grad).
Tensor tf_gru_backward(const Tensor& d_new, const Tensor& state, const Tensor& gates,
                       const Tensor& cand, const Tensor& gate_weight_t,
                       const Tensor& candidate_weight_t, Tensor d_projected, Tensor d_gates_c,
                       Tensor d_cand_c, bool state_grad) {
  const char* op = "tf_gru_backward";
  const auto c = product_type(state, gate_weight_t, op);
  TORCH_CHECK(state.dim() == 2, op, ": the state must be (H, B)");
  const int64_t h = state.size(0), batch = state.size(1);
  expect(state, at::kFloat, {h, batch}, "state", op);
  expect(d_new, at::kFloat, {h, batch}, "d_new", op, false);
  expect(gates, at::kFloat, {2 * h, batch}, "gates", op);
  expect(cand, at::kFloat, {h, batch}, "cand", op);
  expect(gate_weight_t, c, {h, 2 * h}, "gate_weight_t", op, false);
  expect(candidate_weight_t, c, {h, h}, "candidate_weight_t", op, false);
  expect(d_projected, at::kFloat, {3 * h, batch}, "d_projected", op);
  expect(d_gates_c, c, {2 * h, batch}, "d_gates_c", op);
  expect(d_cand_c, c, {h, batch}, "d_cand_c", op);
  return by_weight_type(gate_weight_t, [&](auto c) {
    return backward_step<decltype(c)>(with_rows(d_new), state, gates, cand, gate_weight_t,
                                      candidate_weight_t, d_projected, d_gates_c, d_cand_c,
                                      state_grad);
  });
}

// tf_gru_forward over T steps: projected (3H, T, B) and slots (H, T, B), the layout the
// weight-gradient products want; the initial state (H, B). Returns every state
// (T + 1, H, B), the initial one first, the gates (T, 2H, B) and candidates (T, H, B):
// time-major, so that each step's elementwise passes stream contiguous memory (strided
// rows made them twice as slow). One call, no interpreter between steps.
std::tuple<Tensor, Tensor, Tensor> tf_gru_sequence_forward(const Tensor& projected,
                                                           const Tensor& state,
                                                           const Tensor& gate_weight,
                                                           const Tensor& candidate_weight,
                                                           Tensor state_c,
                                                           Tensor reset_state_c) {
  const char* op = "tf_gru_sequence_forward";
  const auto c = product_type(state, gate_weight, op);
  TORCH_CHECK(state.dim() == 2 && projected.dim() == 3, op,
              ": the state must be (H, B) and projected (3H, T, B)");
  const int64_t h = state.size(0), steps = projected.size(1), batch = state.size(1);
  expect(projected, at::kFloat, {3 * h, steps, batch}, "projected", op, false);
  expect(gate_weight, c, {2 * h, h}, "gate_weight", op, false);
  expect(candidate_weight, c, {h, h}, "candidate_weight", op, false);
  expect(state_c, c, {h, steps, batch}, "state_c", op);
  expect(reset_state_c, c, {h, steps, batch}, "reset_state_c", op);
  Tensor states = at::empty({steps + 1, h, batch}, state.options());
  Tensor gates = at::empty({steps, 2 * h, batch}, state.options());
  Tensor cand = at::empty({steps, h, batch}, state.options());
  states[0].copy_(state);
  if (steps > 0) state_c.select(1, 0).copy_(state);
  by_weight_type(gate_weight, [&](auto c) {
    for (int64_t t = 0; t < steps; ++t) {
      const Tensor next_state_c = t + 1 < steps ? state_c.select(1, t + 1) : Tensor();
      forward_step<decltype(c)>(with_rows(projected.select(1, t)), states[t], gate_weight,
                                candidate_weight, state_c.select(1, t),
                                reset_state_c.select(1, t), gates[t], cand[t], states[t + 1],
                                next_state_c);
    }
  });
  return {states, gates, cand};
}

// The chain rule of tf_gru_sequence_forward, last step first. d_outputs (T, H, B) are
// the gradients of states 1..T (if the outputs were used), d_final that of state T (if
// it was); writes d_projected (3H, T, B) and the products' output gradients into the
// (N, T, B) slots; returns the initial state's gradient (undefined unless state_grad).
Tensor tf_gru_sequence_backward(const std::optional<Tensor>& d_outputs,
                                const std::optional<Tensor>& d_final, const Tensor& states,
                                const Tensor& gates, const Tensor& cand,
                                const Tensor& gate_weight_t, const Tensor& candidate_weight_t,
                                Tensor d_projected, Tensor d_gates_c, Tensor d_cand_c,
                                bool state_grad) {
  const char* op = "tf_gru_sequence_backward";
  const auto c = product_type(states, gate_weight_t, op);
  TORCH_CHECK(states.dim() == 3 && gates.dim() == 3, op,
              ": states must be (T + 1, H, B) and gates (T, 2H, B)");
  const int64_t h = states.size(1), steps = gates.size(0), batch = states.size(2);
  expect(states, at::kFloat, {steps + 1, h, batch}, "states", op);
  expect(gates, at::kFloat, {steps, 2 * h, batch}, "gates", op);
  expect(cand, at::kFloat, {steps, h, batch}, "cand", op);
  if (d_outputs.has_value() && d_outputs->defined()) {
    expect(*d_outputs, at::kFloat, {steps, h, batch}, "d_outputs", op, false);
  }
  if (d_final.has_value() && d_final->defined()) {
    expect(*d_final, at::kFloat, {h, batch}, "d_final", op, false);
  }
  expect(gate_weight_t, c, {h, 2 * h}, "gate_weight_t", op, false);
  expect(candidate_weight_t, c, {h, h}, "candidate_weight_t", op, false);
  expect(d_projected, at::kFloat, {3 * h, steps, batch}, "d_projected", op);
  expect(d_gates_c, c, {2 * h, steps, batch}, "d_gates_c", op);
  expect(d_cand_c, c, {h, steps, batch}, "d_cand_c", op);
  const bool has_outputs = d_outputs.has_value() && d_outputs->defined();
  Tensor carry = d_final.has_value() && d_final->defined()
                     ? d_final->contiguous()
                     : at::zeros({h, batch}, states.options());
  return by_weight_type(gate_weight_t, [&](auto c) {
    for (int64_t t = steps - 1; t >= 0; --t) {
      const Tensor d_new = has_outputs ? carry + (*d_outputs)[t] : carry;
      carry = backward_step<decltype(c)>(d_new, states[t], gates[t], cand[t], gate_weight_t,
                                         candidate_weight_t, d_projected.select(1, t),
                                         d_gates_c.select(1, t), d_cand_c.select(1, t),
                                         state_grad || t > 0);
    }
    return carry;
  });
}

// Rows [begin, end) of src (rows, cols) into dst (cols, rows) and, if `cast` is not
// null, into cast (rows, cols) as well: both from one read of the source.
template <typename out_t>
void transpose_rows(const float* src, out_t* dst, out_t* cast, int64_t rows, int64_t cols,
                    int64_t begin, int64_t end) {
  constexpr int64_t tile = 32;  // a 32 x 32 fp32 tile is 4 KB: both sides stay in L1
  for (int64_t i0 = begin; i0 < end; i0 += tile) {
    const int64_t i1 = std::min(i0 + tile, end);
    for (int64_t j0 = 0; j0 < cols; j0 += tile) {
      const int64_t j1 = std::min(j0 + tile, cols);
      for (int64_t j = j0; j < j1; ++j) {
        for (int64_t i = i0; i < i1; ++i) store(dst[j * rows + i], src[i * cols + j]);
      }
      if (cast == nullptr) continue;
      for (int64_t i = i0; i < i1; ++i) {
        for (int64_t j = j0; j < j1; ++j) store(cast[i * cols + j], src[i * cols + j]);
      }
    }
  }
}

// (rows, cols) fp32 -> contiguous (cols, rows) in `dtype`, tiled (ATen's copy of a
// transposed view streams one side with a large stride), and, with `also_cast`, the
// untransposed weight in `dtype` too, from the same read (else an undefined tensor).
std::tuple<Tensor, Tensor> transposed_copy(const Tensor& weight, at::ScalarType dtype,
                                           bool also_cast) {
  TORCH_CHECK(weight.dim() == 2 && weight.scalar_type() == at::kFloat,
              "transposed_copy wants a 2-D float32 tensor");
  TORCH_CHECK(dtype == at::kFloat || dtype == at::kBFloat16,
              "transposed_copy casts to float32 or bfloat16");
  const Tensor src = weight.contiguous();
  const int64_t rows = src.size(0), cols = src.size(1);
  Tensor out = at::empty({cols, rows}, src.options().dtype(dtype));
  Tensor cast = also_cast ? at::empty({rows, cols}, out.options()) : Tensor();
  const float* in = src.const_data_ptr<float>();
  auto run = [&](auto* dst, auto* cast_dst) {
    at::parallel_for(0, rows, 256, [&](int64_t begin, int64_t end) {
      transpose_rows(in, dst, cast_dst, rows, cols, begin, end);
    });
  };
  if (dtype == at::kFloat) {
    run(out.mutable_data_ptr<float>(), also_cast ? cast.mutable_data_ptr<float>() : nullptr);
  } else {
    run(reinterpret_cast<uint16_t*>(out.data_ptr()),
        also_cast ? reinterpret_cast<uint16_t*>(cast.data_ptr()) : nullptr);
  }
  return {out, cast};
}

}  // namespace

TORCH_LIBRARY(motionlab, m) {
  m.def(
      "tf_gru_forward(Tensor projected, Tensor state, Tensor gate_weight, "
      "Tensor candidate_weight, Tensor(a!) state_c, Tensor(b!) reset_state_c) "
      "-> (Tensor, Tensor, Tensor)");
  m.def(
      "tf_gru_backward(Tensor d_new, Tensor state, Tensor gates, Tensor cand, "
      "Tensor gate_weight_t, Tensor candidate_weight_t, Tensor(a!) d_projected, "
      "Tensor(b!) d_gates_c, Tensor(c!) d_cand_c, bool state_grad) -> Tensor");
  m.def(
      "tf_gru_sequence_forward(Tensor projected, Tensor state, Tensor gate_weight, "
      "Tensor candidate_weight, Tensor(a!) state_c, Tensor(b!) reset_state_c) "
      "-> (Tensor, Tensor, Tensor)");
  m.def(
      "tf_gru_sequence_backward(Tensor? d_outputs, Tensor? d_final, Tensor states, "
      "Tensor gates, Tensor cand, Tensor gate_weight_t, Tensor candidate_weight_t, "
      "Tensor(a!) d_projected, Tensor(b!) d_gates_c, Tensor(c!) d_cand_c, bool state_grad) "
      "-> Tensor");
  m.def(
      "transposed_copy(Tensor weight, ScalarType dtype, bool also_cast=False) "
      "-> (Tensor, Tensor)");
}

TORCH_LIBRARY_IMPL(motionlab, CPU, m) {
  m.impl("tf_gru_forward", &tf_gru_forward);
  m.impl("tf_gru_backward", &tf_gru_backward);
  m.impl("tf_gru_sequence_forward", &tf_gru_sequence_forward);
  m.impl("tf_gru_sequence_backward", &tf_gru_sequence_backward);
  m.impl("transposed_copy", &transposed_copy);
}
