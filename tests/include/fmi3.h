/*
 * The FMI 3.0 function types the native test programs call (fmi3FunctionTypes.h of FMI 3.0.1,
 * written with plain C types: fmi3Instance = void*, fmi3Boolean = bool, fmi3Status = int,
 * fmi3ValueReference = unsigned int, fmi3Float64 = double, fmi3Int64 = long long).
 */
#ifndef TESTS_FMI3_H
#define TESTS_FMI3_H
#include <stdbool.h>
#include <stddef.h>

typedef void (*fmi3Log)(void *env, int status, const char *category, const char *message);
typedef void *fmi3InstantiateCoSimulationTYPE(const char *name, const char *token, const char *resources,
                                              bool visible, bool logging, bool eventModeUsed,
                                              bool earlyReturnAllowed, const unsigned *required,
                                              size_t nRequired, void *env, fmi3Log log,
                                              void *intermediateUpdate);
typedef void *fmi3InstantiateModelExchangeTYPE(const char *name, const char *token,
                                               const char *resources, bool visible, bool logging,
                                               void *env, fmi3Log log);
typedef void fmi3FreeInstanceTYPE(void *);
typedef int fmi3EnterInitializationModeTYPE(void *, bool toleranceDefined, double tolerance,
                                            double startTime, bool stopTimeDefined, double stopTime);
typedef int fmi3InstanceTYPE(void *); /* ExitInitializationMode, Terminate, EnterContinuousTimeMode */
typedef int fmi3GetFloat64TYPE(void *, const unsigned *, size_t, double *, size_t);
typedef int fmi3SetFloat64TYPE(void *, const unsigned *, size_t, const double *, size_t);
typedef int fmi3SetInt64TYPE(void *, const unsigned *, size_t, const long long *, size_t);
typedef int fmi3DoStepTYPE(void *, double t, double h, bool noSetFMUStatePrior, bool *eventHandlingNeeded,
                           bool *terminateSimulation, bool *earlyReturn, double *lastSuccessfulTime);
typedef int fmi3GetFMUStateTYPE(void *, void **);
typedef int fmi3SerializedFMUStateSizeTYPE(void *, void *, size_t *);
typedef int fmi3SerializeFMUStateTYPE(void *, void *, unsigned char *, size_t);
typedef int fmi3DeserializeFMUStateTYPE(void *, const unsigned char *, size_t, void **);
typedef int fmi3SetFMUStateTYPE(void *, void *);
typedef int fmi3FreeFMUStateTYPE(void *, void **);
typedef int fmi3UpdateDiscreteStatesTYPE(void *, bool *needUpdate, bool *terminate, bool *nominalsChanged,
                                         bool *valuesChanged, bool *nextEventTimeDefined,
                                         double *nextEventTime);
typedef int fmi3ArrayTYPE(void *, double *, size_t); /* GetContinuousStates, ...Derivatives */
typedef int fmi3SetContinuousStatesTYPE(void *, const double *, size_t);
typedef int fmi3SetTimeTYPE(void *, double);
#endif
