/* The C types and status codes of the FMI 2.0 standard (fmi2TypesPlatform.h and
 * fmi2FunctionTypes.h of the standard), declared here so that the runtime needs no other
 * header. The layouts and values are the standard's; only the names of this file are ours.
 * Part of the rpsgen C FMU runtime (fmu/c/); see fmu/c/README.md. */
#ifndef RPS3_FMI2_H
#define RPS3_FMI2_H

#include <stddef.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;

#define fmi2True 1
#define fmi2False 0

typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;

/* Passed in by the importer as plain ints and checked (an out-of-range value is an error). */
#define RPS3_FMI2_MODEL_EXCHANGE 0
#define RPS3_FMI2_CO_SIMULATION 1
#define RPS3_FMI2_DO_STEP_STATUS 0
#define RPS3_FMI2_PENDING_STATUS 1
#define RPS3_FMI2_LAST_SUCCESSFUL_TIME 2
#define RPS3_FMI2_TERMINATED 3

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);

typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;

/* Only the fmi2* functions are exported from the shared library. */
#if defined(_WIN32)
#define RPS3_FMI2_EXPORT __declspec(dllexport)
#elif defined(__GNUC__)
#define RPS3_FMI2_EXPORT __attribute__((visibility("default")))
#else
#define RPS3_FMI2_EXPORT
#endif

#endif
