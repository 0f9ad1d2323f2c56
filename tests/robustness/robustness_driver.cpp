// The whole robustness table (issue 7), one cover file per process (OCCT's STEP translator is
// not thread-safe), and the report that turns the result files into docs/ROBUSTNESS.md.
//   knotmark-robustness run COVER --work DIR --out RESULTS.tsv [--other OTHER_COVER] [--max-embed S]
//   knotmark-robustness report --out ROBUSTNESS.md [--analysis FILE] [--command CMD] RESULTS.tsv...
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <sys/utsname.h>

#include "attacks.h"
#include "trial.h"

namespace {

using namespace knotmark;
using namespace knotmark::robust;

int usage() {
  std::cerr << "usage: knotmark-robustness run COVER --work DIR --out RESULTS.tsv [--other COVER2] [--max-embed S] [--attacks ID,ID...]\n"
            << "       knotmark-robustness attack ID MARKED ORIGINAL OUT\n"
               "       knotmark-robustness report --out ROBUSTNESS.md [--analysis FILE] [--command CMD] RESULTS.tsv...\n";
  return 1;
}

const std::vector<std::string> control_ids = {"wrong_key", "unmarked", "other_cover"};

int run(int argc, char** argv) {
  if (argc < 3) return usage();
  const fs::path cover_path = argv[2];
  fs::path work = fs::temp_directory_path(), out, other;
  double max_embed = 1e9;
  std::string only;  // ",id1,id2,": run only these attacks and controls (for quick checks)
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--work") work = argv[i + 1];
    else if (flag == "--out") out = argv[i + 1];
    else if (flag == "--other") other = argv[i + 1];
    else if (flag == "--max-embed") max_embed = std::atof(argv[i + 1]);
    else if (flag == "--attacks") only = "," + std::string(argv[i + 1]) + ",";
    else return usage();
  }
  if (out.empty()) return usage();
  fs::create_directories(work);
  std::ofstream results(out, std::ios::app);
  const std::string name = cover_path.filename().string();
  auto mark = mark_cover(cover_path, work);
  if (!mark) {
    results << "# skipped\t" << name << '\t' << mark.error().message << '\n';
    std::cerr << name << ": " << mark.error().message << '\n';
    return 0;
  }
  results << "# cover\t" << name << '\t' << mark->truth.size() << '\t' << mark->max_payload << '\t'
          << mark->embed_seconds << '\n';
  results.flush();
  if (mark->embed_seconds > max_embed) {
    results << "# skipped\t" << name << "\tembed took " << mark->embed_seconds << " s\n";
    return 0;
  }
  auto wanted = [&](const std::string& id) { return only.empty() || only.find("," + id + ",") != std::string::npos; };
  for (const Attack& attack : all_attacks()) {
    if (!wanted(attack.id)) continue;
    const Outcome o = run_attack(*mark, attack.id, work);
    results << to_tsv(o) << '\n';
    results.flush();
    std::cerr << name << ' ' << attack.id << ": " << (o.recovered ? "recovered" : "lost") << ", slot error rate "
              << o.slot_error_rate() << " (" << o.seconds << " s) " << o.note << '\n';
  }
  std::optional<Cover> other_cover;
  if (!other.empty())
    if (auto c = read_cover(other)) other_cover = *c;
  for (const std::string& id : control_ids) {
    if (!wanted(id)) continue;
    const Outcome o = run_control(*mark, id, other_cover ? &*other_cover : nullptr);
    results << to_tsv(o) << '\n';
  }
  std::error_code ec;
  fs::remove(mark->marked, ec);
  return 0;
}

std::string percent(double x) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(x < 0.1 && x > 0 ? 1 : 0) << 100 * x << " %";
  return os.str();
}

std::string machine() {
  utsname u{};
  uname(&u);
  std::string cpu;
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return std::string(u.sysname) + " " + u.release + " " + u.machine + ", " + cpu;
}

int report(int argc, char** argv) {
  fs::path out, analysis;
  std::string command;
  std::vector<fs::path> inputs;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--out" && i + 1 < argc) out = argv[++i];
    else if (arg == "--analysis" && i + 1 < argc) analysis = argv[++i];
    else if (arg == "--command" && i + 1 < argc) command = argv[++i];
    else inputs.emplace_back(arg);
  }
  if (out.empty() || inputs.empty()) return usage();

  struct CoverInfo { std::size_t slots = 0, max_payload = 0; double embed = 0; };
  std::map<std::string, CoverInfo> covers;
  std::map<std::string, std::string> skipped;
  std::vector<Outcome> outcomes;
  for (const fs::path& input : inputs) {
    std::ifstream in(input);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("# cover\t", 0) == 0) {
        std::istringstream ls(line.substr(8));
        std::string name;
        CoverInfo c;
        std::getline(ls, name, '\t');
        ls >> c.slots >> c.max_payload >> c.embed;
        covers[name] = c;
      } else if (line.rfind("# skipped\t", 0) == 0) {
        const std::string rest = line.substr(10);
        skipped[rest.substr(0, rest.find('\t'))] = rest.substr(rest.find('\t') + 1);
      } else if (auto o = from_tsv(line)) {
        outcomes.push_back(*o);
      }
    }
  }
  for (const auto& [name, why] : skipped) covers.erase(name);

  std::vector<std::string> order;
  for (const Attack& a : all_attacks()) order.push_back(a.id);
  order.insert(order.end(), control_ids.begin(), control_ids.end());
  std::map<std::string, std::string> description;
  for (const Attack& a : all_attacks()) description[a.id] = a.description;
  description["wrong_key"] = "control: the marked copy extracted under another key";
  description["unmarked"] = "control: the unmarked original extracted as if it were marked";
  description["other_cover"] = "control: the marked copy extracted with another model as the original";

  std::ofstream md(out);
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  md << "# Robustness of the mark\n\n"
     << "Generated by `tests/robustness/run_robustness.sh` (driver `knotmark-robustness`, sources in\n"
     << "`tests/robustness/`). Each cover gets the 16-byte message `" << trial_message << "` under a fixed key\n"
     << "in the default splice mode at the default robustness (8 bits per slot, 64-bit MAC, the mark\n"
     << "survives the loss of a quarter of the slots); each attack is applied to the marked copy, and\n"
     << "the message is extracted with the original (`knotmark::extract`, as `knotmark extract\n"
     << "--original`). **Slot error rate** = (erased + wrongly read slots) / slots, against the symbols\n"
     << "a clean read of the marked copy gives (the reading that decoded, else the preferred one).\n\n"
     << "- Date: " << date << "\n- Machine: " << machine() << "\n";
  if (!command.empty()) md << "- Command: `" << command << "`\n";
  md << "- Covers: " << covers.size() << " (list at the end)\n\n";

  md << "## Summary\n\n"
     << "| attack | what | recovered | wrong payload | slot error rate (mean, min–max) | why slots were lost (total over covers) |\n"
     << "|---|---|---|---|---|---|\n";
  for (const std::string& id : order) {
    std::size_t n = 0, recovered = 0, wrong = 0, failed = 0;
    double sum = 0, lo = 1, hi = 0;
    std::map<std::string, std::size_t> reasons;
    std::map<std::string, std::size_t> notes;
    for (const Outcome& o : outcomes) {
      if (o.attack != id || !covers.count(o.file)) continue;
      if (!o.applied || !o.readable) {
        ++failed;
        ++notes[o.note.substr(0, 60)];
        continue;
      }
      ++n;
      recovered += o.recovered;
      wrong += o.wrong_payload;
      sum += o.slot_error_rate();
      lo = std::min(lo, o.slot_error_rate());
      hi = std::max(hi, o.slot_error_rate());
      for (const auto& [r, c] : o.erasures) reasons[r] += c;
    }
    std::string why;
    std::vector<std::pair<std::size_t, std::string>> sorted;
    for (const auto& [r, c] : reasons) sorted.emplace_back(c, r);
    std::sort(sorted.rbegin(), sorted.rend());
    for (const auto& [c, r] : sorted) why += (why.empty() ? "" : ", ") + r + " " + std::to_string(c);
    for (const auto& [note, c] : notes) why += (why.empty() ? "" : "; ") + std::string("not run: ") + note + " ×" + std::to_string(c);
    md << "| `" << id << "` | " << description[id] << " | " << recovered << "/" << n
       << (n ? " (" + percent(double(recovered) / double(n)) + ")" : std::string()) << " | " << wrong << " | "
       << (n ? percent(sum / double(n)) + ", " + percent(lo) + "–" + percent(hi) : std::string("—")) << " | "
       << (why.empty() ? "—" : why) << " |\n";
  }

  if (!analysis.empty()) {
    std::ifstream a(analysis);
    md << '\n' << a.rdbuf();
  }

  md << "\n## Per cover\n\nEach cell: recovered (✓) or not (✗), then the slot error rate; `n/a`: the attack or the\n"
     << "read failed (see the result files).\n\n| cover | slots |";
  for (const std::string& id : order) md << ' ' << id << " |";
  md << "\n|---|---|";
  for (std::size_t i = 0; i < order.size(); ++i) md << "---|";
  md << '\n';
  for (const auto& [name, info] : covers) {
    md << "| " << name << " | " << info.slots << " |";
    for (const std::string& id : order) {
      const auto it = std::find_if(outcomes.begin(), outcomes.end(),
                                   [&](const Outcome& o) { return o.file == name && o.attack == id; });
      if (it == outcomes.end()) md << " |";
      else if (!it->applied || !it->readable) md << " n/a |";
      else md << ' ' << (it->wrong_payload ? "WRONG" : it->recovered ? "✓" : "✗") << ' ' << percent(it->slot_error_rate()) << " |";
    }
    md << '\n';
  }
  md << "\n## Covers\n\n| cover | slots | max payload (bytes) | embed (s) |\n|---|---|---|---|\n";
  for (const auto& [name, info] : covers)
    md << "| " << name << " | " << info.slots << " | " << info.max_payload << " | " << std::fixed << std::setprecision(1)
       << info.embed << " |\n";
  if (!skipped.empty()) {
    md << "\nLeft out:\n\n";
    for (const auto& [name, why] : skipped) md << "- " << name << ": " << why << '\n';
  }
  return md ? 0 : 6;
}

/// One attack on one file, for trying the CLI on it: attack ID MARKED ORIGINAL OUT.
int attack_one(int argc, char** argv) {
  if (argc != 6) return usage();
  const Attack* attack = find_attack(argv[2]);
  if (!attack) return usage();
  auto applied = attack->apply({argv[3], argv[4], 1}, argv[5]);
  if (!applied) std::cerr << applied.error().message << '\n';
  return applied ? 0 : 6;
}

}  // namespace

int main(int argc, char** argv) {
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  if (argc < 2) return usage();
  const std::string mode = argv[1];
  if (mode == "run") return run(argc, argv);
  if (mode == "report") return report(argc, argv);
  if (mode == "attack") return attack_one(argc, argv);
  return usage();
}
