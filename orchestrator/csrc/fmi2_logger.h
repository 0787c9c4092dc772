/* Interface between the C logger shim (fmi2_logger.c) and the orchestrator's Rust code. The
 * layout of orchestrator_log_environment is mirrored by a #[repr(C)] struct in
 * orchestrator/src/fmu/logger.rs: change both together. */
#ifndef ORCHESTRATOR_FMI2_LOGGER_H
#define ORCHESTRATOR_FMI2_LOGGER_H

#include <stddef.h>

/* Bytes of the formatted message buffer, NUL included (mirrored as LOG_CAPACITY in Rust). */
#define ORCHESTRATOR_LOG_CAPACITY 4096

/* Receives one formatted message: text is NUL-terminated and holds at most
 * ORCHESTRATOR_LOG_CAPACITY - 1 bytes; full_length is the length of the whole formatted
 * message (larger when it was truncated); format_failed is nonzero when vsnprintf refused the
 * format and text is the unformatted format string. Strings are valid during the call only. */
typedef void (*orchestrator_log_sink)(void *context, const char *instance_name, int status,
                                      const char *category, const char *text,
                                      size_t full_length, int format_failed);

/* What the importer passes as fmi2ComponentEnvironment. */
typedef struct {
    orchestrator_log_sink sink;
    void *context;
} orchestrator_log_environment;

#endif
