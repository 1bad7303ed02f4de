#pragma once
// Closed-form dynamics of a serial chain as straight-line code (fj-chain-codegen, docs/robots.md).
//
// Method: SerialChain's own recursive Newton-Euler pass (fj/model/serial_chain.hpp) runs once
// on a recording scalar, `Expr`, whose every operation adds a node to an expression graph
// instead of computing. The joints' constants enter as numbers, so the graph folds them:
// constant op constant is computed, x*0 = 0, x*1 = x, x*(-1) = -x, x+0 = x, x-x = 0, x+(k-x) = k, a
// constant times a constant times x is one constant times x; and it is hash-consed (one node
// per distinct operation on the same operands, commutative operands ordered), so a common
// subexpression exists once. The symbols are, per joint, q_i (prismatic joints), sin q_i and
// cos q_i (revolute joints) and q'_i. From the graph only the nodes the outputs reach are
// emitted, one local per node, as a C++ function templated on the scalar.
//
//   M(q):        column k = M e_k (Newton-Euler at q' = 0, q'' = e_k, no gravity); the lower
//                triangle is emitted and mirrored.
//   C(q, q') q': Newton-Euler at (q, q', v = q', a = 0) without gravity.
//   g(q):        at q' = 0, a = 0 with gravity.
//   C q' + g:    the plant's bias force, in one pass.
//
// The folding assumes finite inputs (0 * x is 0 even for an infinite x). Host only (heap).
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "fj/math/sin_cos.hpp"
#include "fj/model/serial_chain.hpp"

namespace fj::sim::codegen {

enum class Op : std::uint8_t { kConst, kSym, kAdd, kSub, kMul, kNeg };
enum class SymKind : std::uint8_t { kQ, kSin, kCos, kDq };

struct Node {
  Op op = Op::kConst;
  int a = -1, b = -1;    // operands (node ids) of kAdd, kSub, kMul (a, b), kNeg (a)
  double value = 0.0;    // kConst
  SymKind sym = SymKind::kQ;
  int joint = -1;        // kSym
};

// The expression graph: nodes in creation order, so each node's operands precede it.
class Graph {
 public:
  int constant(double v);
  int symbol(SymKind kind, int joint);
  int add(int a, int b);
  int sub(int a, int b);
  int mul(int a, int b);
  int neg(int a);

  const std::vector<Node>& nodes() const { return nodes_; }
  bool is_const(int id, double v) const { return nodes_[static_cast<std::size_t>(id)].op == Op::kConst &&
                                                 nodes_[static_cast<std::size_t>(id)].value == v; }
  // Every node's value at a point (q, dq of the chain's joint count): the graph interpreted.
  std::vector<double> evaluate(const std::vector<double>& q, const std::vector<double>& dq) const;

 private:
  int intern(const Node& n);
  std::vector<Node> nodes_;
  std::unordered_map<std::string, int> index_;
};

// The graph Expr operations record into; set for one thread by a Recording in scope.
Graph& current_graph();
class Recording {
 public:
  explicit Recording(Graph& g);
  ~Recording();
  Recording(const Recording&) = delete;
  Recording& operator=(const Recording&) = delete;

 private:
  Graph* previous_;
};

// A node of the current graph, with the arithmetic SerialChain's templates use.
class Expr {
 public:
  Expr() : id_(current_graph().constant(0.0)) {}
  Expr(double v) : id_(current_graph().constant(v)) {}  // NOLINT: constants mix with Expr implicitly
  static Expr node(int id) {
    Expr e;
    e.id_ = id;
    return e;
  }
  int id() const { return id_; }

  friend Expr operator+(const Expr& a, const Expr& b) { return node(current_graph().add(a.id_, b.id_)); }
  friend Expr operator-(const Expr& a, const Expr& b) { return node(current_graph().sub(a.id_, b.id_)); }
  friend Expr operator*(const Expr& a, const Expr& b) { return node(current_graph().mul(a.id_, b.id_)); }
  friend Expr operator-(const Expr& a) { return node(current_graph().neg(a.id_)); }
  Expr& operator+=(const Expr& b) { return *this = *this + b; }
  Expr& operator-=(const Expr& b) { return *this = *this - b; }
  Expr& operator*=(const Expr& b) { return *this = *this * b; }

 private:
  int id_;
};

}  // namespace fj::sim::codegen

namespace Eigen {
template <>
struct NumTraits<fj::sim::codegen::Expr> : NumTraits<double> {
  using Real = fj::sim::codegen::Expr;
  using NonInteger = fj::sim::codegen::Expr;
  using Nested = fj::sim::codegen::Expr;
  using Literal = fj::sim::codegen::Expr;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 1, AddCost = 1, MulCost = 1 };
};
}  // namespace Eigen

namespace fj::sim::codegen {

// sin and cos of a joint's q symbol: the joint's sin and cos symbols (the only angles the chain
// takes sines of).
SinCos<Expr> sin_cos(const Expr& q);

// One generated function: its graph and its outputs (node ids).
struct Program {
  Graph graph;
  std::vector<int> outputs;
};

struct ChainPrograms {
  int dof = 0;
  std::vector<JointKind> kinds;
  Program inertia_lower;  // M(r, c) for r >= c, row by row
  Program coriolis_dq;    // C(q, q') q'
  Program gravity;        // g(q)
  Program bias;           // C(q, q') q' + g(q)
};

namespace detail {
template <int N>
std::array<Vec<Expr, N>, 2> symbols(Graph& g, const SerialChain<double, N>& c) {
  Vec<Expr, N> q, dq;
  for (int i = 0; i < N; ++i) {
    q(i) = Expr::node(g.symbol(SymKind::kQ, i));
    dq(i) = Expr::node(g.symbol(SymKind::kDq, i));
    static_cast<void>(c);
  }
  return {q, dq};
}
}  // namespace detail

template <int N>
ChainPrograms record(const SerialChain<double, N>& c) {
  ChainPrograms p;
  p.dof = N;
  for (const ChainJoint<double>& j : c.joints) p.kinds.push_back(j.kind);
  {
    Recording r(p.inertia_lower.graph);
    const auto [q, dq] = detail::symbols<N>(p.inertia_lower.graph, c);
    const Vec<Expr, N> zero = Vec<Expr, N>::Constant(Expr(0.0));
    SquareMat<Expr, N> m;
    for (int k = 0; k < N; ++k) {
      Vec<Expr, N> e = zero;
      e(k) = Expr(1.0);
      m.col(k) = c.template dynamics<Expr>(q, zero, zero, e, false);
    }
    for (int row = 0; row < N; ++row)
      for (int col = 0; col <= row; ++col) p.inertia_lower.outputs.push_back(m(row, col).id());
  }
  const auto pass = [&c](Program& out, bool with_velocity, bool with_gravity) {
    Recording r(out.graph);
    const auto [q, dq] = detail::symbols<N>(out.graph, c);
    const Vec<Expr, N> zero = Vec<Expr, N>::Constant(Expr(0.0));
    const Vec<Expr, N> v = with_velocity ? dq : zero;
    const Vec<Expr, N> tau = c.template dynamics<Expr>(q, v, v, zero, with_gravity);
    for (int i = 0; i < N; ++i) out.outputs.push_back(tau(i).id());
  };
  pass(p.coriolis_dq, true, false);
  pass(p.gravity, false, true);
  pass(p.bias, true, true);
  return p;
}

// The programs' values at (q, dq), by interpreting the graphs: M (full), C q', g, C q' + g.
struct Evaluated {
  std::vector<double> inertia;  // row-major N x N
  std::vector<double> coriolis_dq, gravity, bias;
};
Evaluated evaluate(const ChainPrograms& p, const std::vector<double>& q, const std::vector<double>& dq);

// Operation counts of a program's emitted code (multiplications, additions and subtractions,
// negations).
struct OpCount {
  int mul = 0, add = 0, neg = 0;
};
OpCount count_ops(const Program& p);

// The header: `struct <name> { kDof; template <class T> static inertia(q), coriolis_dq(q, dq),
// gravity(q), bias(q, dq) }` in namespace fj::robots. `provenance` is the comment lines naming
// where it came from.
std::string emit_header(const ChainPrograms& p, const std::string& name, const std::string& provenance);

}  // namespace fj::sim::codegen

