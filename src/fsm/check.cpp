// Model checks of a loaded chart: unreachable states, events nothing raises, conflicting
// transitions. (Unknown states, doo on composites and missing initial connectors are found
// while resolving, in host.cpp.)
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <string>
#include <vector>

#include "itasc/core/source.hpp"
#include "itasc/core/suggest.hpp"
#include "itasc/fsm/chart.hpp"

namespace itasc::fsm {

namespace {

std::string at(const SourceRegion& w) { return w.file + ":" + std::to_string(w.line); }

// A small Lua tokenizer: enough to find the string literals passed to send_events / raise, and
// the line each token starts on.
struct Token {
  enum Kind { Name, String, Punct } kind;
  std::string text;
  int line = 0;
};

std::vector<Token> tokenize(const std::string& src) {
  std::vector<Token> out;
  std::size_t i = 0;
  const std::size_t n = src.size();
  // Lines are counted lazily: the line of position `pos` from the last one asked for.
  int line = 1;
  std::size_t counted = 0;
  auto line_at = [&](std::size_t pos) {
    for (; counted < pos && counted < n; ++counted) line += src[counted] == '\n' ? 1 : 0;
    return line;
  };
  auto long_bracket = [&](std::size_t pos, std::size_t& level) {
    // at '[': [[ or [=*[
    std::size_t j = pos + 1;
    level = 0;
    while (j < n && src[j] == '=') {
      ++level;
      ++j;
    }
    return j < n && src[j] == '[' ? j + 1 : std::string::npos;
  };
  auto skip_long = [&](std::size_t from, std::size_t level, std::string* text) {
    const std::string close = "]" + std::string(level, '=') + "]";
    const std::size_t end = src.find(close, from);
    if (text != nullptr)
      *text = src.substr(from, end == std::string::npos ? std::string::npos : end - from);
    return end == std::string::npos ? n : end + close.size();
  };
  while (i < n) {
    const char c = src[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (c == '-' && i + 1 < n && src[i + 1] == '-') {
      std::size_t level = 0;
      const std::size_t open =
          i + 2 < n && src[i + 2] == '[' ? long_bracket(i + 2, level) : std::string::npos;
      if (open != std::string::npos) {
        i = skip_long(open, level, nullptr);
      } else {
        const std::size_t nl = src.find('\n', i);
        i = nl == std::string::npos ? n : nl + 1;
      }
    } else if (c == '"' || c == '\'') {
      std::string text;
      std::size_t j = i + 1;
      while (j < n && src[j] != c && src[j] != '\n') {
        if (src[j] == '\\' && j + 1 < n) {
          text += src[j + 1];
          j += 2;
        } else {
          text += src[j++];
        }
      }
      out.push_back({Token::String, text, line_at(i)});
      i = j + 1;
    } else if (c == '[') {
      std::size_t level = 0;
      const std::size_t open = long_bracket(i, level);
      if (open != std::string::npos) {
        std::string text;
        const int at = line_at(i);
        i = skip_long(open, level, &text);
        out.push_back({Token::String, text, at});
      } else {
        out.push_back({Token::Punct, "[", line_at(i)});
        ++i;
      }
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t j = i;
      while (j < n && (std::isalnum(static_cast<unsigned char>(src[j])) || src[j] == '_')) ++j;
      out.push_back({Token::Name, src.substr(i, j - i), line_at(i)});
      i = j;
    } else {
      out.push_back({Token::Punct, std::string(1, c), line_at(i)});
      ++i;
    }
  }
  return out;
}

}  // namespace

// Events some action of these files raises: every string literal among the arguments of
// `send_events(...)` / `send_event(...)`, and the first one of `raise(...)`. Every
// `itasc.raise(event, 'target')` with a literal target goes to `sites`, every
// `itasc.<function>(...)` to `calls` (with its first argument when that is a literal).
std::vector<std::string> scan_raised_events(const std::vector<std::string>& files,
                                            std::vector<RaiseSite>* sites,
                                            std::vector<HostCallSite>* calls) {
  std::vector<std::string> out;
  for (const std::string& f : files) {
    const auto text = read_file(f);
    if (!text) continue;
    const std::vector<Token> toks = tokenize(*text);
    auto is = [&toks](std::size_t k, Token::Kind kind, const char* t) {
      return k < toks.size() && toks[k].kind == kind && toks[k].text == t;
    };
    for (std::size_t i = 0; i + 1 < toks.size(); ++i) {
      // itasc.<function>('name' [, number] ...): the literal name, and a number literal that
      // follows it (the tokenizer gives digits, signs and points one by one).
      if (calls != nullptr && i >= 2 && toks[i].kind == Token::Name &&
          is(i - 1, Token::Punct, ".") && is(i - 2, Token::Name, "itasc") &&
          (i < 3 || !is(i - 3, Token::Punct, ".")) && is(i + 1, Token::Punct, "(") &&
          i + 3 < toks.size() && toks[i + 2].kind == Token::String &&
          toks[i + 3].kind == Token::Punct &&
          (toks[i + 3].text == ")" || toks[i + 3].text == ",")) {
        HostCallSite site{
            toks[i].text, toks[i + 2].text, true, false, 0.0, SourceRegion{f, toks[i].line, 0}};
        if (toks[i + 3].text == ",") {
          std::string num;
          std::size_t k = i + 4;
          for (; k < toks.size() && toks[k].kind == Token::Punct &&
                 toks[k].text.find_first_not_of("0123456789.-+") == std::string::npos;
               ++k) {
            num += toks[k].text;
          }
          if (!num.empty() && k < toks.size() && is(k, Token::Punct, ")")) {
            char* end = nullptr;
            const double v = std::strtod(num.c_str(), &end);
            if (end == num.c_str() + num.size()) {
              site.has_number = true;
              site.number = v;
            }
          }
        }
        calls->push_back(std::move(site));
      } else if (calls != nullptr && i >= 2 && toks[i].kind == Token::Name &&
                 is(i - 1, Token::Punct, ".") && is(i - 2, Token::Name, "itasc") &&
                 (i < 3 || !is(i - 3, Token::Punct, ".")) && is(i + 1, Token::Punct, "(")) {
        // Any other call: only its function is checked.
        calls->push_back(HostCallSite{toks[i].text, std::string(), false, false, 0.0,
                                      SourceRegion{f, toks[i].line, 0}});
      }
      if (sites != nullptr && i >= 2 && is(i, Token::Name, "raise") &&
          is(i - 1, Token::Punct, ".") && is(i - 2, Token::Name, "itasc") &&
          is(i + 1, Token::Punct, "(")) {
        // itasc.raise(a, b): each argument a single string literal, or not looked at.
        const bool lit_event = i + 2 < toks.size() && toks[i + 2].kind == Token::String;
        std::size_t k = i + 2;
        int depth = 1;
        for (; k < toks.size(); ++k) {
          if (toks[k].kind != Token::Punct) continue;
          const std::string& p = toks[k].text;
          if (p == "(" || p == "{" || p == "[") ++depth;
          if (p == ")" || p == "}" || p == "]") --depth;
          if (depth == 0 || (depth == 1 && p == ",")) break;
        }
        if (k + 2 < toks.size() && is(k, Token::Punct, ",") && toks[k + 1].kind == Token::String &&
            toks[k + 2].kind == Token::Punct &&
            (toks[k + 2].text == ")" || toks[k + 2].text == ",")) {
          sites->push_back({lit_event && k == i + 3 ? toks[i + 2].text : std::string(),
                            toks[k + 1].text, SourceRegion{f, toks[i].line, 0}});
        }
      }
      if (toks[i].kind != Token::Name) continue;
      const bool all = toks[i].text == "send_events" || toks[i].text == "send_event";
      const bool first_only = toks[i].text == "raise";
      if (!all && !first_only) continue;
      if (toks[i + 1].kind != Token::Punct || toks[i + 1].text != "(") continue;
      int depth = 0;
      for (std::size_t j = i + 1; j < toks.size(); ++j) {
        if (toks[j].kind == Token::Punct && (toks[j].text == "(" || toks[j].text == "{")) ++depth;
        if (toks[j].kind == Token::Punct && (toks[j].text == ")" || toks[j].text == "}")) {
          if (--depth == 0) break;
        }
        if (toks[j].kind == Token::String && depth == 1) {
          if (std::find(out.begin(), out.end(), toks[j].text) == out.end())
            out.push_back(toks[j].text);
          if (first_only) break;
        }
      }
    }
  }
  return out;
}

void check_model(const ChartModel& m, const std::vector<std::string>& known_events,
                 bool warn_unraised, Diagnostics& diags) {
  const std::size_t n = m.nodes.size();
  auto node = [&m](NodeId id) -> const Node& { return m.nodes[static_cast<std::size_t>(id)]; };

  // Reachability: from root.initial along transitions; an active state has active ancestors,
  // and entering a composite reaches its initial connector.
  std::vector<char> reach(n, 0);
  reach[0] = 1;
  for (bool changed = true; changed;) {
    changed = false;
    auto mark = [&](NodeId id) {
      if (id != kNoNode && reach[static_cast<std::size_t>(id)] == 0) {
        reach[static_cast<std::size_t>(id)] = 1;
        changed = true;
      }
    };
    for (std::size_t i = 0; i < n; ++i) {
      if (reach[i] == 0) continue;
      const Node& nd = m.nodes[i];
      if (nd.parent != kNoNode) mark(nd.parent);
      if (nd.is_composite()) mark(nd.initial);
      for (TransitionId t : nd.out) {
        mark(m.transitions[static_cast<std::size_t>(t)].written_tgt);
        mark(m.transitions[static_cast<std::size_t>(t)].tgt);
      }
    }
  }
  for (std::size_t i = 1; i < n; ++i) {
    const Node& nd = m.nodes[i];
    if (reach[i] != 0 || !nd.is_state() || reach[static_cast<std::size_t>(nd.parent)] == 0)
      continue;
    diags.warning(nd.fqn, "unreachable state: no transition leads to it or into it", nd.where,
                  "add a transition with tgt='" + nd.name + "' (or remove the state)");
  }

  // Events that nothing raises.
  if (warn_unraised) {
    std::vector<std::string> raisable = known_events;
    raisable.insert(raisable.end(), m.raised_events.begin(), m.raised_events.end());
    raisable.insert(raisable.end(), m.external_events.begin(), m.external_events.end());
    raisable.emplace_back("e_init_fsm");
    for (const Node& nd : m.nodes) {
      if (nd.is_leaf()) raisable.push_back("e_done@" + nd.fqn);
    }
    // Once per event, at its first use: the same event on many transitions is one mistake.
    std::vector<EventId> reported;
    for (std::size_t ti = 0; ti < m.transitions.size(); ++ti) {
      const Transition& t = m.transitions[ti];
      for (std::size_t k = 0; k < t.events.size(); ++k) {
        const std::string& e = m.event_name(t.events[k]);
        if (std::find(raisable.begin(), raisable.end(), e) != raisable.end()) continue;
        if (std::find(reported.begin(), reported.end(), t.events[k]) != reported.end()) continue;
        reported.push_back(t.events[k]);
        int others = 0;
        for (std::size_t tj = ti + 1; tj < m.transitions.size(); ++tj) {
          const auto& ev = m.transitions[tj].events;
          if (std::find(ev.begin(), ev.end(), t.events[k]) != ev.end()) ++others;
        }
        std::string help;
        if (e.rfind("e_done@", 0) == 0) {
          const NodeId s = m.find(e.substr(7));
          if (s != kNoNode && node(s).is_composite()) {
            help = "only leaf states complete: " + node(s).fqn +
                   " is composite and never raises e_done; use a sub-state's completion";
          }
        }
        if (help.empty()) help = did_you_mean(e, raisable);
        if (help.empty()) {
          help = "raise it with rfsm.send_events(fsm, '" + e +
                 "') in an action, or list it in the root's external_events = {...} when another "
                 "level or the host sends it";
        }
        diags.warning(t.path + ".events",
                      "event '" + e + "' of transition " +
                          m.transition_label(static_cast<TransitionId>(ti)) +
                          " is never raised: no action sends it, it is no completion event, and "
                          "the host does not declare it" +
                          (others == 0 ? std::string()
                                       : " (" + std::to_string(others) + " more transition" +
                                             (others == 1 ? "" : "s") + " use it)"),
                      t.where, std::move(help));
      }
    }
  }

  // Conflicting transitions: same source, an event in common (or no events at all), same pn,
  // no guard on either: which one runs would be an accident of ordering.
  for (const Node& nd : m.nodes) {
    for (std::size_t a = 0; a < nd.out.size(); ++a) {
      const Transition& ta = m.transitions[static_cast<std::size_t>(nd.out[a])];
      if (ta.has_guard) continue;
      for (std::size_t b = a + 1; b < nd.out.size(); ++b) {
        const Transition& tb = m.transitions[static_cast<std::size_t>(nd.out[b])];
        if (tb.has_guard || tb.pn != ta.pn) continue;
        std::string shared;
        if (ta.events.empty() || tb.events.empty()) {
          shared = ta.events.empty() && tb.events.empty() ? "" : "any event";
          if (ta.events.empty() && tb.events.empty()) shared = "no events";
        } else {
          for (EventId e : ta.events) {
            if (std::find(tb.events.begin(), tb.events.end(), e) != tb.events.end()) {
              shared = "'" + m.event_name(e) + "'";
              break;
            }
          }
        }
        if (shared.empty()) continue;
        auto tgt = [&](const Transition& t) { return node(t.written_tgt).fqn; };
        diags.error(tb.path,
                    "conflicting transitions from " + nd.fqn + " on " + shared + " (pn " +
                        std::to_string(ta.pn) + ", no guard): to " + tgt(ta) + " (" + at(ta.where) +
                        ") and to " + tgt(tb) + " (" + at(tb.where) + ")",
                    tb.where, "give one a higher pn, or a guard");
      }
    }
  }
}

}  // namespace itasc::fsm
