#include "fj/sim/robots/chain_codegen.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace fj::sim::codegen {
namespace {

thread_local Graph* g_current = nullptr;

std::string hex_const(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "T(%a)", v);
  return buf;
}

}  // namespace

Graph& current_graph() {
  if (g_current == nullptr) throw std::logic_error("codegen::Expr used outside a Recording");
  return *g_current;
}

Recording::Recording(Graph& g) : previous_(g_current) { g_current = &g; }
Recording::~Recording() { g_current = previous_; }

int Graph::intern(const Node& n) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &n.value, sizeof bits);
  char key[96];
  std::snprintf(key, sizeof key, "%d:%d:%d:%llx:%d:%d", static_cast<int>(n.op), n.a, n.b,
                static_cast<unsigned long long>(bits), static_cast<int>(n.sym), n.joint);
  const auto [it, inserted] = index_.try_emplace(key, static_cast<int>(nodes_.size()));
  if (inserted) nodes_.push_back(n);
  return it->second;
}

int Graph::constant(double v) {
  Node n;
  n.op = Op::kConst;
  n.value = v == 0.0 ? 0.0 : v;  // one zero (-0 folds into +0)
  return intern(n);
}

int Graph::symbol(SymKind kind, int joint) {
  Node n;
  n.op = Op::kSym;
  n.sym = kind;
  n.joint = joint;
  return intern(n);
}

int Graph::neg(int a) {
  const Node& x = nodes_[static_cast<std::size_t>(a)];
  if (x.op == Op::kConst) return constant(-x.value);
  if (x.op == Op::kNeg) return x.a;
  if (x.op == Op::kSub) return sub(x.b, x.a);
  if (x.op == Op::kMul && nodes_[static_cast<std::size_t>(x.a)].op == Op::kConst)
    return mul(constant(-nodes_[static_cast<std::size_t>(x.a)].value), x.b);
  Node n;
  n.op = Op::kNeg;
  n.a = a;
  return intern(n);
}

int Graph::add(int a, int b) {
  const Node x = nodes_[static_cast<std::size_t>(a)];
  const Node y = nodes_[static_cast<std::size_t>(b)];
  if (x.op == Op::kConst && y.op == Op::kConst) return constant(x.value + y.value);
  if (is_const(a, 0.0)) return b;
  if (is_const(b, 0.0)) return a;
  if (y.op == Op::kNeg) return sub(a, y.a);
  if (x.op == Op::kNeg) return sub(b, x.a);
  // x + (k - x) = k (Rodrigues' c + (1 - c) u_i^2 about a frame axis), to rounding.
  if (y.op == Op::kSub && y.b == a && nodes_[static_cast<std::size_t>(y.a)].op == Op::kConst) return y.a;
  if (x.op == Op::kSub && x.b == b && nodes_[static_cast<std::size_t>(x.a)].op == Op::kConst) return x.a;
  Node n;
  n.op = Op::kAdd;
  n.a = a < b ? a : b;
  n.b = a < b ? b : a;
  return intern(n);
}

int Graph::sub(int a, int b) {
  const Node x = nodes_[static_cast<std::size_t>(a)];
  const Node y = nodes_[static_cast<std::size_t>(b)];
  if (x.op == Op::kConst && y.op == Op::kConst) return constant(x.value - y.value);
  if (a == b) return constant(0.0);
  if (is_const(b, 0.0)) return a;
  if (is_const(a, 0.0)) return neg(b);
  if (y.op == Op::kNeg) return add(a, y.a);
  Node n;
  n.op = Op::kSub;
  n.a = a;
  n.b = b;
  return intern(n);
}

int Graph::mul(int a, int b) {
  if (nodes_[static_cast<std::size_t>(b)].op == Op::kConst && nodes_[static_cast<std::size_t>(a)].op != Op::kConst)
    std::swap(a, b);  // a constant factor first
  const Node x = nodes_[static_cast<std::size_t>(a)];
  const Node y = nodes_[static_cast<std::size_t>(b)];
  if (x.op == Op::kConst) {
    if (y.op == Op::kConst) return constant(x.value * y.value);
    if (x.value == 0.0) return constant(0.0);
    if (x.value == 1.0) return b;
    if (x.value == -1.0) return neg(b);
    if (y.op == Op::kNeg) return mul(constant(-x.value), y.a);
    if (y.op == Op::kMul && nodes_[static_cast<std::size_t>(y.a)].op == Op::kConst)
      return mul(constant(x.value * nodes_[static_cast<std::size_t>(y.a)].value), y.b);
  } else {
    if (x.op == Op::kNeg && y.op == Op::kNeg) return mul(x.a, y.a);
    if (x.op == Op::kNeg) return neg(mul(x.a, b));
    if (y.op == Op::kNeg) return neg(mul(a, y.a));
    if (a > b) std::swap(a, b);
  }
  Node n;
  n.op = Op::kMul;
  n.a = a;
  n.b = b;
  return intern(n);
}

std::vector<double> Graph::evaluate(const std::vector<double>& q, const std::vector<double>& dq) const {
  std::vector<double> v(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    const auto at = [&v](int k) { return v[static_cast<std::size_t>(k)]; };
    switch (n.op) {
      case Op::kConst: v[i] = n.value; break;
      case Op::kSym: {
        const double qi = q.at(static_cast<std::size_t>(n.joint));
        switch (n.sym) {
          case SymKind::kQ: v[i] = qi; break;
          case SymKind::kSin: v[i] = std::sin(qi); break;
          case SymKind::kCos: v[i] = std::cos(qi); break;
          case SymKind::kDq: v[i] = dq.at(static_cast<std::size_t>(n.joint)); break;
        }
        break;
      }
      case Op::kAdd: v[i] = at(n.a) + at(n.b); break;
      case Op::kSub: v[i] = at(n.a) - at(n.b); break;
      case Op::kMul: v[i] = at(n.a) * at(n.b); break;
      case Op::kNeg: v[i] = -at(n.a); break;
    }
  }
  return v;
}

SinCos<Expr> sin_cos(const Expr& q) {
  Graph& g = current_graph();
  const Node& n = g.nodes()[static_cast<std::size_t>(q.id())];
  if (n.op != Op::kSym || n.sym != SymKind::kQ)
    throw std::logic_error("codegen::sin_cos: the argument is not a joint position symbol");
  const int j = n.joint;
  return {Expr::node(g.symbol(SymKind::kSin, j)), Expr::node(g.symbol(SymKind::kCos, j))};
}

Evaluated evaluate(const ChainPrograms& p, const std::vector<double>& q, const std::vector<double>& dq) {
  const auto outputs = [&](const Program& prog) {
    const std::vector<double> v = prog.graph.evaluate(q, dq);
    std::vector<double> out;
    for (int id : prog.outputs) out.push_back(v[static_cast<std::size_t>(id)]);
    return out;
  };
  Evaluated e;
  const int n = p.dof;
  const std::vector<double> lower = outputs(p.inertia_lower);
  e.inertia.assign(static_cast<std::size_t>(n * n), 0.0);
  std::size_t k = 0;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c <= r; ++c, ++k) {
      e.inertia[static_cast<std::size_t>(r * n + c)] = lower[k];
      e.inertia[static_cast<std::size_t>(c * n + r)] = lower[k];
    }
  e.coriolis_dq = outputs(p.coriolis_dq);
  e.gravity = outputs(p.gravity);
  e.bias = outputs(p.bias);
  return e;
}

namespace {

std::vector<bool> reachable(const Program& p) {
  const std::vector<Node>& nodes = p.graph.nodes();
  std::vector<bool> live(nodes.size(), false);
  for (int id : p.outputs) live[static_cast<std::size_t>(id)] = true;
  for (std::size_t i = nodes.size(); i-- > 0;) {
    if (!live[i]) continue;
    const Node& n = nodes[i];
    if (n.a >= 0) live[static_cast<std::size_t>(n.a)] = true;
    if (n.b >= 0) live[static_cast<std::size_t>(n.b)] = true;
  }
  return live;
}

std::string operand(const Graph& g, int id) {
  const Node& n = g.nodes()[static_cast<std::size_t>(id)];
  const std::string j = std::to_string(n.joint);
  switch (n.op) {
    case Op::kConst: return hex_const(n.value);
    case Op::kSym:
      switch (n.sym) {
        case SymKind::kQ: return "q(" + j + ")";
        case SymKind::kSin: return "sc" + j + ".sin";
        case SymKind::kCos: return "sc" + j + ".cos";
        case SymKind::kDq: return "dq(" + j + ")";
      }
      break;
    default: break;
  }
  return "t" + std::to_string(id);
}

// The function body: sin_cos of the joints used, one local per live operation.
std::string body(const Program& p, int dof, bool takes_dq) {
  const std::vector<Node>& nodes = p.graph.nodes();
  const std::vector<bool> live = reachable(p);
  std::vector<bool> trig(static_cast<std::size_t>(dof), false);
  bool uses_q = false, uses_dq = false;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (!live[i] || nodes[i].op != Op::kSym) continue;
    if (nodes[i].sym == SymKind::kDq) {
      uses_dq = true;
    } else {
      uses_q = true;
      if (nodes[i].sym != SymKind::kQ) trig[static_cast<std::size_t>(nodes[i].joint)] = true;
    }
  }
  std::ostringstream s;
  if (!uses_q) s << "    static_cast<void>(q);\n";
  if (takes_dq && !uses_dq) s << "    static_cast<void>(dq);\n";
  for (int j = 0; j < dof; ++j)
    if (trig[static_cast<std::size_t>(j)]) s << "    const SinCos<T> sc" << j << " = sin_cos(q(" << j << "));\n";
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    if (!live[i] || n.op == Op::kConst || n.op == Op::kSym) continue;
    s << "    const T t" << i << " = ";
    switch (n.op) {
      case Op::kAdd: s << operand(p.graph, n.a) << " + " << operand(p.graph, n.b); break;
      case Op::kSub: s << operand(p.graph, n.a) << " - " << operand(p.graph, n.b); break;
      case Op::kMul: s << operand(p.graph, n.a) << " * " << operand(p.graph, n.b); break;
      case Op::kNeg: s << "-" << operand(p.graph, n.a); break;
      default: break;
    }
    s << ";\n";
  }
  return s.str();
}

std::string vector_function(const Program& p, int dof, const std::string& comment, const std::string& fn,
                            bool takes_dq) {
  const std::string n = std::to_string(dof);
  const OpCount ops = count_ops(p);
  std::ostringstream s;
  s << "  // " << comment << " (" << ops.mul << " multiplications, " << ops.add << " additions, " << ops.neg
    << " negations).\n"
    << "  template <class T>\n  static Vec<T, " << n << "> " << fn << "(const Vec<T, " << n << ">& q"
    << (takes_dq ? ", const Vec<T, " + n + ">& dq" : "") << ") {\n"
    << body(p, dof, takes_dq) << "    Vec<T, " << n << "> tau;\n";
  for (int i = 0; i < dof; ++i) s << "    tau(" << i << ") = " << operand(p.graph, p.outputs[static_cast<std::size_t>(i)]) << ";\n";
  s << "    return tau;\n  }\n";
  return s.str();
}

}  // namespace

OpCount count_ops(const Program& p) {
  const std::vector<bool> live = reachable(p);
  OpCount c;
  for (std::size_t i = 0; i < live.size(); ++i) {
    if (!live[i]) continue;
    switch (p.graph.nodes()[i].op) {
      case Op::kMul: ++c.mul; break;
      case Op::kAdd:
      case Op::kSub: ++c.add; break;
      case Op::kNeg: ++c.neg; break;
      default: break;
    }
  }
  return c;
}

std::string emit_header(const ChainPrograms& p, const std::string& name, const std::string& provenance) {
  const std::string n = std::to_string(p.dof);
  std::ostringstream h;
  h << "#pragma once\n" << provenance
    << "// Closed-form rigid-body dynamics of the chain (fj/sim/robots/chain_codegen.hpp): SerialChain's\n"
    << "// Newton-Euler pass recorded once with the kinematic and inertial constants folded, zeros\n"
    << "// pruned and common subexpressions shared. Straight-line, allocation-free, any scalar with\n"
    << "// +, -, * and fj::sin_cos. Gravity -9.81 m/s^2 along the base's z.\n"
    << "#include \"fj/math/sin_cos.hpp\"\n#include \"fj/math/types.hpp\"\n\n"
    << "namespace fj::robots {\n\n"
    << "struct " << name << " {\n  static constexpr int kDof = " << p.dof << ";\n\n";
  const OpCount mo = count_ops(p.inertia_lower);
  h << "  // M(q), symmetric: the lower triangle computed and mirrored (" << mo.mul << " multiplications, " << mo.add
    << " additions, " << mo.neg << " negations).\n"
    << "  template <class T>\n  static SquareMat<T, " << n << "> inertia(const Vec<T, " << n << ">& q) {\n"
    << body(p.inertia_lower, p.dof, false) << "    SquareMat<T, " << n << "> m;\n";
  std::size_t k = 0;
  for (int r = 0; r < p.dof; ++r)
    for (int c = 0; c <= r; ++c, ++k) {
      h << "    m(" << r << ", " << c << ") = " << operand(p.inertia_lower.graph, p.inertia_lower.outputs[k]) << ";\n";
      if (c != r) h << "    m(" << c << ", " << r << ") = m(" << r << ", " << c << ");\n";
    }
  h << "    return m;\n  }\n\n"
    << vector_function(p.coriolis_dq, p.dof, "C(q, dq) dq, the Christoffel-consistent C of SerialChain", "coriolis_dq", true)
    << "\n"
    << vector_function(p.gravity, p.dof, "g(q)", "gravity", false) << "\n"
    << vector_function(p.bias, p.dof, "C(q, dq) dq + g(q), the plant's bias force, in one pass", "bias", true)
    << "};\n\n}  // namespace fj::robots\n";
  return h.str();
}

}  // namespace fj::sim::codegen
