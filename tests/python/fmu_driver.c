/* A minimal FMI 2.0 co-simulation importer for tests/python/test_fmu_platforms.py.
 *
 * The same file is compiled with zig cc for x86_64-windows-gnu (run with wine64 against an
 * FMU's binaries/win64 DLL) and for x86_64-linux-gnu (run natively against its binaries/linux64
 * library), so that the two platforms' binaries get exactly the same calls with exactly the same
 * arguments. Numbers travel in binary files of little-endian IEEE doubles, never through text,
 * so nothing is rounded on the way in or out.
 *
 *   fmu_driver inverse LIB GUID RESOURCE_URI TIMES OUT VR,VR,...
 *       setupExperiment(start = times[0], stop = times[n-1]), initialization, then
 *       doStep(times[k], times[k+1] - times[k]) for every k; OUT gets the Real outputs VR,...
 *       at times[0] and after every step (n rows).
 *
 *   fmu_driver closed PLANT_LIB PLANT_GUID PLANT_URI CTRL_LIB CTRL_GUID CTRL_URI REF OUT VRS
 *       examples/fmu/closed_loop.py's run(mode="closed"): the forward FMU as the plant, the
 *       inverse FMU with trajectory = 0 as the computed-torque controller. REF holds step, Kp,
 *       Kd, the number of steps, the plant's six start values, then per step q_ref, qd_ref,
 *       qdd_ref (9 doubles). VRS: 28 value references, comma separated: the plant's six
 *       *_start parameters, its six states z..gammad, its inputs F1..F3, the controller's
 *       trajectory, its nine inputs z..gammadd and its outputs F1..F3. OUT gets one row per
 *       step: the plant's six states before the step, the forces the plant got (9 doubles).
 *       Stops like the example when a doStep returns fmi2Discard; the exit status is 0, and
 *       stderr says at which step.
 *
 * Strict C99 apart from the loader (LoadLibraryA / dlopen).
 */
#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status;
enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending };
enum { fmi2ModelExchange, fmi2CoSimulation };

typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

typedef struct {
    const char *name;
    fmi2Component c;
    fmi2Component (*instantiate)(const char *, int, const char *, const char *,
                                 const fmi2CallbackFunctions *, int, int);
    fmi2Status (*setupExperiment)(fmi2Component, int, double, double, int, double);
    fmi2Status (*enterInit)(fmi2Component);
    fmi2Status (*exitInit)(fmi2Component);
    fmi2Status (*setReal)(fmi2Component, const fmi2ValueReference *, size_t, const double *);
    fmi2Status (*getReal)(fmi2Component, const fmi2ValueReference *, size_t, double *);
    fmi2Status (*setInteger)(fmi2Component, const fmi2ValueReference *, size_t, const int *);
    fmi2Status (*doStep)(fmi2Component, double, double, int);
    fmi2Status (*terminate)(fmi2Component);
    void (*freeInstance)(fmi2Component);
} Fmu;

static void die(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("fmu_driver: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    exit(2);
}

static void logger(void *env, const char *instance, fmi2Status status, const char *category,
                   const char *message, ...)
{
    va_list ap;
    (void)env;
    va_start(ap, message);
    fprintf(stderr, "[%s] %s (status %d): ", instance ? instance : "?", category ? category : "",
            status);
    vfprintf(stderr, message, ap);
    fputc('\n', stderr);
    va_end(ap);
}

static void *sym(void *lib, const char *path, const char *name)
{
#ifdef _WIN32
    void *f = (void *)GetProcAddress((HMODULE)lib, name);
#else
    void *f = dlsym(lib, name);
#endif
    if (f == NULL) {
        die("%s: no symbol %s", path, name);
    }
    return f;
}

/* Object pointer to function pointer: not ISO C, but what every loader needs. */
#define LOAD(f, member, name) memcpy(&(f)->member, (void *[]){sym(lib, path, name)}, sizeof(void *))

static void load(Fmu *f, const char *name, const char *path, const char *guid, const char *uri)
{
    static const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
#ifdef _WIN32
    void *lib = (void *)LoadLibraryA(path);
    if (lib == NULL) {
        die("LoadLibraryA(%s) failed: error %lu", path, (unsigned long)GetLastError());
    }
#else
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (lib == NULL) {
        die("dlopen(%s) failed: %s", path, dlerror());
    }
#endif
    f->name = name;
    LOAD(f, instantiate, "fmi2Instantiate");
    LOAD(f, setupExperiment, "fmi2SetupExperiment");
    LOAD(f, enterInit, "fmi2EnterInitializationMode");
    LOAD(f, exitInit, "fmi2ExitInitializationMode");
    LOAD(f, setReal, "fmi2SetReal");
    LOAD(f, getReal, "fmi2GetReal");
    LOAD(f, setInteger, "fmi2SetInteger");
    LOAD(f, doStep, "fmi2DoStep");
    LOAD(f, terminate, "fmi2Terminate");
    LOAD(f, freeInstance, "fmi2FreeInstance");
    f->c = f->instantiate(name, fmi2CoSimulation, guid, uri, &cb, 0, 0);
    if (f->c == NULL) {
        die("%s: fmi2Instantiate returned NULL", name);
    }
}

static void check(const Fmu *f, const char *what, fmi2Status s)
{
    if (s != fmi2OK && s != fmi2Warning) {
        die("%s: %s returned status %d", f->name, what, s);
    }
}

static void close_fmu(Fmu *f)
{
    check(f, "fmi2Terminate", f->terminate(f->c));
    f->freeInstance(f->c);
}

static size_t parse_vrs(const char *text, fmi2ValueReference *out, size_t max)
{
    size_t n = 0;
    const char *p = text;
    while (*p) {
        char *end;
        unsigned long v = strtoul(p, &end, 10);
        if (end == p || n == max) {
            die("bad value reference list %s", text);
        }
        out[n++] = (fmi2ValueReference)v;
        p = *end == ',' ? end + 1 : end;
        if (*end != ',' && *end != '\0') {
            die("bad value reference list %s", text);
        }
    }
    return n;
}

static double *read_doubles(const char *path, size_t *count)
{
    FILE *in = fopen(path, "rb");
    long size = 0;
    double *data;
    if (in == NULL || fseek(in, 0, SEEK_END) != 0 || (size = ftell(in)) < 0 ||
        fseek(in, 0, SEEK_SET) != 0) {
        die("cannot read %s", path);
    }
    *count = (size_t)size / sizeof(double);
    data = (double *)malloc((size_t)size + sizeof(double));
    if (data == NULL || fread(data, sizeof(double), *count, in) != *count) {
        die("cannot read %s", path);
    }
    fclose(in);
    return data;
}

static void write_doubles(FILE *out, const double *x, size_t n)
{
    if (fwrite(x, sizeof(double), n, out) != n) {
        die("write failed");
    }
}

static int inverse(char **argv)
{
    fmi2ValueReference vr[512];
    size_t n_times, k, m = parse_vrs(argv[6], vr, 512);
    double *times = read_doubles(argv[4], &n_times), y[512];
    FILE *out = fopen(argv[5], "wb");
    Fmu f;
    if (out == NULL || n_times < 2) {
        die("cannot write %s, or fewer than two times", argv[5]);
    }
    load(&f, "inverse", argv[1], argv[2], argv[3]);
    check(&f, "fmi2SetupExperiment", f.setupExperiment(f.c, 0, 0.0, times[0], 1, times[n_times - 1]));
    check(&f, "fmi2EnterInitializationMode", f.enterInit(f.c));
    check(&f, "fmi2ExitInitializationMode", f.exitInit(f.c));
    check(&f, "fmi2GetReal", f.getReal(f.c, vr, m, y));
    write_doubles(out, y, m);
    for (k = 0; k + 1 < n_times; k++) {
        check(&f, "fmi2DoStep", f.doStep(f.c, times[k], times[k + 1] - times[k], 1));
        check(&f, "fmi2GetReal", f.getReal(f.c, vr, m, y));
        write_doubles(out, y, m);
    }
    close_fmu(&f);
    if (fclose(out) != 0) {
        die("cannot write %s", argv[5]);
    }
    free(times);
    return 0;
}

static int closed(char **argv)
{
    fmi2ValueReference vr[28];
    size_t n_ref, steps, k, i;
    double *ref = read_doubles(argv[7], &n_ref);
    FILE *out = fopen(argv[8], "wb");
    Fmu plant, ctrl;
    const int input_mode = 0;
    double step, kp, kd;
    if (parse_vrs(argv[9], vr, 28) != 28) {
        die("expected 28 value references");
    }
    if (out == NULL || n_ref < 10) {
        die("cannot write %s, or no reference", argv[8]);
    }
    step = ref[0];
    kp = ref[1];
    kd = ref[2];
    steps = (size_t)ref[3];
    if (n_ref != 10 + 9 * steps) {
        die("%s: %lu doubles for %lu steps", argv[7], (unsigned long)n_ref, (unsigned long)steps);
    }
    load(&plant, "plant", argv[1], argv[2], argv[3]);
    check(&plant, "fmi2SetupExperiment", plant.setupExperiment(plant.c, 0, 0.0, 0.0, 0, 0.0));
    check(&plant, "fmi2EnterInitializationMode", plant.enterInit(plant.c));
    check(&plant, "fmi2SetReal", plant.setReal(plant.c, vr, 6, ref + 4));
    check(&plant, "fmi2ExitInitializationMode", plant.exitInit(plant.c));
    load(&ctrl, "controller", argv[4], argv[5], argv[6]);
    check(&ctrl, "fmi2SetupExperiment", ctrl.setupExperiment(ctrl.c, 0, 0.0, 0.0, 0, 0.0));
    check(&ctrl, "fmi2EnterInitializationMode", ctrl.enterInit(ctrl.c));
    check(&ctrl, "fmi2SetInteger", ctrl.setInteger(ctrl.c, vr + 15, 1, &input_mode));
    check(&ctrl, "fmi2ExitInitializationMode", ctrl.exitInit(ctrl.c));
    for (k = 0; k < steps; k++) {
        const double t = (double)k * step;
        const double *q_ref = ref + 10 + 9 * k, *qd_ref = q_ref + 3, *qdd_ref = q_ref + 6;
        double x[6], u[9], row[9];
        fmi2Status s;
        check(&plant, "fmi2GetReal", plant.getReal(plant.c, vr + 6, 6, x));
        for (i = 0; i < 6; i++) {
            u[i] = x[i];
            row[i] = x[i];
        }
        for (i = 0; i < 3; i++) {
            /* closed_loop.py: qdd_ref + KD * (qd_ref - qd) + KP * (q_ref - q), left to right. */
            u[6 + i] = qdd_ref[i] + kd * (qd_ref[i] - x[3 + i]) + kp * (q_ref[i] - x[i]);
        }
        check(&ctrl, "fmi2SetReal", ctrl.setReal(ctrl.c, vr + 16, 9, u));
        s = ctrl.doStep(ctrl.c, t, step, 1);
        if (s == fmi2Discard) {
            fprintf(stderr, "fmu_driver: the controller discarded step %lu\n", (unsigned long)k);
            break;
        }
        check(&ctrl, "fmi2DoStep", s);
        check(&ctrl, "fmi2GetReal", ctrl.getReal(ctrl.c, vr + 25, 3, row + 6));
        check(&plant, "fmi2SetReal", plant.setReal(plant.c, vr + 12, 3, row + 6));
        write_doubles(out, row, 9);
        s = plant.doStep(plant.c, t, step, 1);
        if (s == fmi2Discard) {
            fprintf(stderr, "fmu_driver: the plant discarded step %lu\n", (unsigned long)k);
            break;
        }
        check(&plant, "fmi2DoStep", s);
    }
    close_fmu(&plant);
    close_fmu(&ctrl);
    if (fclose(out) != 0) {
        die("cannot write %s", argv[8]);
    }
    free(ref);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 8 && strcmp(argv[1], "inverse") == 0) {
        return inverse(argv + 1);
    }
    if (argc == 11 && strcmp(argv[1], "closed") == 0) {
        return closed(argv + 1);
    }
    die("usage: fmu_driver inverse LIB GUID URI TIMES OUT VRS | closed PLANT_LIB PLANT_GUID "
        "PLANT_URI CTRL_LIB CTRL_GUID CTRL_URI REF OUT VRS");
    return 2;
}
