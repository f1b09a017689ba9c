/*
 * san_hooks.c - defaults for the sanitizer runtimes, linked into every
 * program of a sanitizer build (make SAN=1, the san pass of make test, the
 * libFuzzer targets) and into nothing else.
 *
 * The runtimes call these hooks at start-up; the environment
 * (ASAN_OPTIONS, UBSAN_OPTIONS, LSAN_OPTIONS) still overrides them.
 *
 * Leaks hidden, and only these, all allocated inside system libraries:
 *   libOSMesa    Mesa 22's OSMesaDestroyContext does not free the
 *                framebuffer record OSMesaMakeCurrent made (about 180
 *                bytes a frame; botsim --3d, test_draw_render3d)
 *   libfontconfig  the font cache cairo's text drawing fills and never
 *                finishes (mapedit render, botsim frames, botmon pictures)
 */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libOSMesa.so\n"
           "leak:libfontconfig.so\n";
}

/* ...and says nothing of the leaks it hid, so that a program's standard
 * error stays its own (the scenarios count its lines). */
const char *__lsan_default_options(void);
const char *__lsan_default_options(void) { return "print_suppressions=0"; }

/* Any undefined behaviour stops the program with a stack trace. */
const char *__ubsan_default_options(void);
const char *__ubsan_default_options(void) { return "halt_on_error=1:print_stacktrace=1"; }
