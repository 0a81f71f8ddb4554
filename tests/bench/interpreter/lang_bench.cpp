// Runs one script with the core builtins only: the interpreter's own speed, without the
// start-up cost of the libraries the full tessera executable links (about 250 shared objects).
#include <pthread.h>

#include <iostream>

#include "tess/lang/interpreter.hpp"

namespace {

struct Job {
  const char* path;
  int status = 0;
};

void* run(void* p) {
  auto* job = static_cast<Job*>(p);
  tess::lang::Interpreter in;
  try {
    in.run_file(job->path);
  } catch (const tess::lang::ScriptError& e) {
    std::cerr << e.formatted();
    job->status = 1;
  }
  return nullptr;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: tess_lang_bench FILE.tess\n";
    return 2;
  }
  Job job{argv[1]};
  pthread_attr_t attr;  // deep recursion needs the same large stack as tessera
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, size_t{1} << 30);
  pthread_t thread;
  if (pthread_create(&thread, &attr, run, &job) != 0)
    run(&job);
  else
    pthread_join(thread, nullptr);
  return job.status;
}
