// Linked into every executable of a sanitizer build (FELIS_SANITIZE): what the sanitizers are told
// without any environment variable, so a test, the felis processes it starts and a felis run by
// hand all agree. The suppressions name only the system's GL and X libraries, which are not built
// with sanitizers: Mesa keeps a few allocations for the process's life (valgrind shows the same
// 480 bytes in OSMesaCreateContextAttribs), and its llvmpipe worker threads synchronise in code
// ThreadSanitizer cannot see. A leak or a race in Felis's own code still fails the suite.

extern "C" {

// GLFW dlopens the X extension and GL libraries and dlcloses them in glfwTerminate, after which
// LeakSanitizer cannot name the module of an allocation they kept ("<unknown module>") and no
// suppression can match it. A sanitizer build keeps every library loaded until exit instead.
int dlclose(void* /*handle*/) {
  return 0;
}

const char* __lsan_default_suppressions() {
  return "leak:libOSMesa.so\n"
         "leak:libLLVM-15.so\n"
         "leak:libglapi.so\n"
         "leak:libGLX_mesa.so\n"
         "leak:swrast_dri.so\n"
         "leak:libX11.so\n"
         "leak:libxcb.so\n"
         "leak:libglfw.so\n"
         "leak:libGL.so\n"
         "leak:libGLdispatch.so\n"
         "leak:libXrandr.so\n"
         "leak:libXcursor.so\n"
         "leak:libXi.so\n"
         "leak:libXinerama.so\n"
         "leak:libX11-xcb.so\n"
         "leak:libXext.so\n"
         "leak:libXrender.so\n"
         "leak:libXfixes.so\n";
}

// Only races inside Mesa's own code. (Telling TSan to ignore the calls that X or Mesa make,
// called_from_lib, hides half of a lock/unlock pair and itself produces false mutex reports.)
const char* __tsan_default_suppressions() {
  return "race:libOSMesa.so\n"
         "race:libLLVM-15.so\n"
         "race:swrast_dri.so\n";
}

const char* __ubsan_default_options() {
  return "print_stacktrace=1";
}

const char* __tsan_default_options() {
  return "halt_on_error=1:second_deadlock_stack=1";
}

}  // extern "C"
