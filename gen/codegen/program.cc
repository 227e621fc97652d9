#include "codegen/program.h"

#include <stdexcept>

namespace amcgen::codegen {

OpCount count_ops(const Program& p) {
  OpCount c;
  for (const Op& op : p.ops) {
    switch (op.kind) {
      case OpKind::sum:
        c.multiply_adds += static_cast<long>(op.terms.size());
        break;
      case OpKind::div:
        ++c.divisions;
        break;
      case OpKind::sqrt:
        ++c.square_roots;
        break;
      case OpKind::sin:
      case OpKind::cos:
      case OpKind::wrap:
        ++c.trigonometric;
        break;
      default:
        ++c.comparisons;
        break;
    }
  }
  return c;
}

namespace {

[[noreturn]] void fail(const Program& p, const Op& op, const std::string& why) {
  throw std::logic_error("program: op writing '" + (op.y >= 0 ? p[op.y].name : std::string("?")) + "': " + why);
}

}  // namespace

void check_program(const Program& p) {
  const auto n = p.signals.size();
  std::vector<bool> written(n, false);
  for (int i : p.inputs) written[static_cast<std::size_t>(i)] = true;
  for (int i : p.states) written[static_cast<std::size_t>(i)] = true;
  auto need = [&](const Op& op, int s, SignalType type, const char* what) {
    if (s < 0 || static_cast<std::size_t>(s) >= n) fail(p, op, std::string(what) + " is missing");
    if (!written[static_cast<std::size_t>(s)]) fail(p, op, std::string(what) + " '" + p[s].name + "' is read before it is written");
    if (p[s].type != type)
      fail(p, op, std::string(what) + " '" + p[s].name + "' is a " + (p[s].type == SignalType::flag ? "flag" : "number"));
  };
  for (const Op& op : p.ops) {
    if (op.y < 0 || static_cast<std::size_t>(op.y) >= n) fail(p, op, "no result signal");
    if (written[static_cast<std::size_t>(op.y)]) fail(p, op, "written twice");
    switch (op.kind) {
      case OpKind::sum:
        for (const Term& t : op.terms) {
          need(op, t.a, SignalType::real, "term operand");
          if (t.b >= 0) {
            need(op, t.b, SignalType::real, "term operand");
            if (t.coef != 1.0 && t.coef != -1.0) fail(p, op, "a product term's coefficient is not +-1");
          }
        }
        break;
      case OpKind::div:
      case OpKind::min:
      case OpKind::max:
      case OpKind::less:
        need(op, op.a, SignalType::real, "operand a");
        need(op, op.b, SignalType::real, "operand b");
        break;
      case OpKind::select:
        need(op, op.c, SignalType::flag, "condition");
        need(op, op.a, p[op.y].type, "operand a");
        need(op, op.b, p[op.y].type, "operand b");
        break;
      case OpKind::all:
      case OpKind::any:
        if (op.args.size() < 2) fail(p, op, "all/any of fewer than two flags");
        for (int s : op.args) need(op, s, SignalType::flag, "operand");
        break;
      default:
        need(op, op.a, SignalType::real, "operand");
        break;
    }
    written[static_cast<std::size_t>(op.y)] = true;
  }
  for (int s : p.states) {
    const Signal& st = p[s];
    if (st.next < 0 || !written[static_cast<std::size_t>(st.next)])
      throw std::logic_error("program: state '" + st.name + "' has no next value");
  }
  for (const auto& b : p.status)
    if (b.flag < 0 || p[b.flag].type != SignalType::flag)
      throw std::logic_error("program: status bit '" + b.name + "' is not a flag");
}

}  // namespace amcgen::codegen
