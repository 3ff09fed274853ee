#include "experiments/child_process.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <exception>
#include <latch>
#include <mutex>
#include <shared_mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace ctcr::experiments {

namespace {

void WriteAll(int fd, const std::string& text) {
  for (std::size_t done = 0; done < text.size();) {
    ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // the parent is gone (and the child with it, PDEATHSIG)
    done += static_cast<std::size_t>(n);
  }
}

[[noreturn]] void ChildMain(int fd, pid_t parent, const std::function<int(const SendLine&)>& body) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(1);  // the parent died before prctl
  int code = 1;
  try {
    code = body([fd](const std::string& line) { WriteAll(fd, line + "\n"); });
  } catch (...) {
  }
  // _exit: the parent's buffered output and atexit handlers are not the child's.
  ::_exit(code);
}

// A Worker's wait (for the gate, its child's pipe or exit): it gives up its claim to
// be working for the scope, so that another Worker may fork meanwhile.
class Waiting {
 public:
  explicit Waiting(std::shared_lock<std::shared_mutex>& working) : working_(working) {
    working_.unlock();
  }
  ~Waiting() { working_.lock(); }
  Waiting(const Waiting&) = delete;
  Waiting& operator=(const Waiting&) = delete;

 private:
  std::shared_lock<std::shared_mutex>& working_;
};

std::runtime_error SysError(const char* what) {
  return std::runtime_error(std::string(what) + ": " + std::strerror(errno));
}

}  // namespace

std::string ChildEnd::Describe() const {
  if (signal != 0) {
    const char* name = ::strsignal(signal);
    return "was killed by signal " + std::to_string(signal) + " (" + (name ? name : "unknown") +
           ")";
  }
  return "exited with status " + std::to_string(exit_status);
}

ChildEnd ChildProcesses::Worker::Run(const std::function<int(const SendLine&)>& body,
                                     const SendLine& on_line) {
  int fds[2];
  pid_t pid = 0;
  {
    Waiting waiting(working_);
    std::unique_lock<std::shared_mutex> alone(owner_.gate_);  // every other Worker waits
    if (::pipe2(fds, O_CLOEXEC) != 0) throw SysError("pipe");
    const pid_t parent = ::getpid();
    pid = ::fork();
    if (pid < 0) {
      const std::runtime_error error = SysError("fork");
      ::close(fds[0]);
      ::close(fds[1]);
      throw error;
    }
    if (pid == 0) {
      ::close(fds[0]);
      ChildMain(fds[1], parent, body);
    }
    ::close(fds[1]);
  }
  std::string pending;
  char buf[4096];
  for (;;) {
    ssize_t n;
    int read_errno;
    {
      Waiting waiting(working_);
      n = ::read(fds[0], buf, sizeof buf);
      read_errno = errno;
    }
    if (n < 0 && read_errno == EINTR) continue;
    if (n <= 0) break;
    pending.append(buf, static_cast<std::size_t>(n));
    for (std::size_t eol; (eol = pending.find('\n')) != std::string::npos;) {
      const std::string line = pending.substr(0, eol);
      pending.erase(0, eol + 1);
      on_line(line);
    }
  }
  ::close(fds[0]);
  int status = 0;
  {
    Waiting waiting(working_);
    while (::waitpid(pid, &status, 0) < 0)
      if (errno != EINTR) throw SysError("waitpid");
  }
  ChildEnd end;
  if (WIFSIGNALED(status)) end.signal = WTERMSIG(status);
  if (WIFEXITED(status)) end.exit_status = WEXITSTATUS(status);
  return end;
}

void ChildProcesses::RunWorkers(int threads, const std::function<void(Worker&)>& work) {
  threads = std::max(threads, 1);
  std::latch started(threads), finished(threads);
  std::mutex mu;
  std::exception_ptr first_error;
  auto run = [&] {
    started.arrive_and_wait();  // every thread made before any forks
    {
      Worker worker(*this);  // held while an error is kept too: that allocates
      try {
        work(worker);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!first_error) first_error = std::current_exception();
      }
    }
    finished.arrive_and_wait();  // no thread ends while another may still fork
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(run);
  run();
  for (auto& t : pool) t.join();
  if (first_error) std::rethrow_exception(first_error);
}

}  // namespace ctcr::experiments
