#include "sift/workflows/child.hpp"

#include <fcntl.h>
#include <spawn.h>

#include "sift/core/errors.hpp"

extern char** environ;

namespace sift::workflows {

pid_t spawn_sift(const std::string& executable, const std::vector<std::string>& args, const std::string& log,
                 bool append) {
  if (executable.empty())
    throw core::RuntimeFailure("cannot start sift " + (args.empty() ? std::string() : args[0]) +
                               ": no sift executable given");
  std::vector<std::string> all{"sift"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC),
                                   0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  // A child is a process of its own, not one more rank: under `mpirun` the launcher's variables (Open MPI's
  // OMPI_*, PMIx's PMIX_*) would make a `sift simulate` child join the parent's MPI job
  // (apps/sift/ranks.hpp).
  std::vector<std::string> env_text;
  for (char** e = environ; *e; ++e) {
    const std::string v = *e;
    if (v.rfind("OMPI_", 0) == 0 || v.rfind("PMIX_", 0) == 0 || v.rfind("PMI_", 0) == 0) continue;
    env_text.push_back(v);
  }
  std::vector<char*> envp;
  for (auto& v : env_text) envp.push_back(v.data());
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, executable.c_str(), &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw core::RuntimeFailure("cannot start sift " + (args.empty() ? std::string() : args[0]));
  return pid;
}

}  // namespace sift::workflows
