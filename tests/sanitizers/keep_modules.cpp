// Preloaded (LD_PRELOAD) into every process of the sanitizer stage only
// (scripts/test.sh, sanitize_tests): dlclose() keeps the library mapped.
//
// Why: glfwTerminate() dlcloses libGL, which unloads libGLX_mesa and the
// Mesa driver. Their per-display state is still allocated then, and once the
// module is gone LeakSanitizer can neither see the globals that pointed at it
// nor name the frames that allocated it: the report says "<unknown module>",
// which no suppression in lsan.supp can match. With the module kept mapped
// that state stays reachable, and anything really leaked is reported with
// named frames (project code included). Never linked into a product binary.
extern "C" int dlclose(void* /*handle*/) { return 0; }
