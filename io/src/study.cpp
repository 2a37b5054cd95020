#include "sift/io/study.hpp"

#include <toml++/toml.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "sift/core/errors.hpp"
#include "sift/io/case.hpp"
#include "toml_reader.hpp"

namespace sift::core {

Study parse_study(const std::string& toml_text, const std::string& origin, const std::string& base_dir) {
  const toml::table root = detail::parse_toml(toml_text, origin, {"study", "runs"}, "[study] or [[runs]]");

  Study s;
  const auto* head = root.get("study");
  if (!head || !head->as_table())
    throw InputError("[study]", "(missing)", "a table [study] with the study's name");
  detail::TableReader r(head->as_table(), "study");
  s.name = r.string("name").value_or("");
  if (s.name.empty()) throw InputError("study.name", "(missing)", "a non-empty string");
  s.concurrent_runs = static_cast<int>(r.integer("concurrent_runs", 0, 1024, false).value_or(0));
  s.threads_per_run = static_cast<int>(r.integer("threads_per_run", 0, 1024, false).value_or(0));
  s.models = r.strings("models").value_or(std::vector<std::string>{});
  r.reject_unknown();

  const auto* runs = root.get("runs");
  const toml::array* arr = runs ? runs->as_array() : nullptr;
  if (!arr || arr->empty()) throw InputError("[[runs]]", "(none)", "at least one [[runs]] table with a case");
  std::set<std::string> names, cases;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const std::string field = "runs[" + std::to_string(i) + "]";
    const auto* t = arr->get(i)->as_table();
    if (!t) throw InputError(field, "(not a table)", "a [[runs]] table");
    detail::TableReader rr(t, field);
    const auto rel = rr.string("case");
    if (!rel || rel->empty()) throw InputError(field + ".case", "(missing)", "the path of a case file");
    const auto seeds = rr.integers("seeds", 0, std::numeric_limits<std::int64_t>::max());
    rr.reject_unknown();
    const std::filesystem::path p = std::filesystem::path(*rel).is_absolute()
                                        ? std::filesystem::path(*rel)
                                        : std::filesystem::path(base_dir) / *rel;
    Case c;
    try {
      c = load_case(p.string());
    } catch (const InputError& e) {
      throw InputError(field + ".case (" + p.string() + ")", e.what(), "a valid case file");
    }
    std::vector<std::uint64_t> list;
    if (seeds)
      for (auto v : *seeds) list.push_back(static_cast<std::uint64_t>(v));
    else
      list.push_back(c.run.seed);
    for (std::size_t k = 0; k < list.size(); ++k) {
      StudyRun run;
      run.case_path = p.lexically_normal().string();
      run.config = c;
      run.seed = list[k];
      run.first_seed = cases.insert(run.case_path).second;  // the case's first run in the file
      run.name = p.stem().string() + "-seed" + std::to_string(list[k]);
      if (!names.insert(run.name).second)
        throw InputError(field + ".seeds", std::to_string(list[k]),
                         "a seed not already listed for this case (" + run.name + " twice)");
      s.runs.push_back(std::move(run));
    }
  }
  return s;
}

Study load_study(const std::string& path) {
  return parse_study(detail::read_toml_file(path, "study file"), path,
                     std::filesystem::path(path).parent_path().string());
}

}  // namespace sift::core
