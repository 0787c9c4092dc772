/* The importer's fmi2CallbackLogger (FMI 2.0 section 2.1.5): a variadic, printf-style C
 * function, which stable Rust cannot define. This shim receives the call, formats the message
 * with its arguments by vsnprintf into a fixed buffer on the stack (no allocation, whatever the
 * message), and forwards the text to the Rust sink named by the component environment.
 *
 * Truncation: a formatted message longer than ORCHESTRATOR_LOG_CAPACITY - 1 bytes is cut to
 * that many bytes (possibly inside a multi-byte UTF-8 character, which the Rust side shows as
 * U+FFFD) and the sink gets the full length vsnprintf reported, so it can say so. A format
 * vsnprintf refuses (negative return) reaches the sink unformatted, with format_failed set. */
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"

#include "fmi2_logger.h"

void orchestrator_fmi2_logger(fmi2ComponentEnvironment environment, fmi2String instance_name,
                              fmi2Status status, fmi2String category, fmi2String message, ...) {
    const orchestrator_log_environment *env = (const orchestrator_log_environment *)environment;
    char text[ORCHESTRATOR_LOG_CAPACITY];
    size_t full_length = 0;
    int format_failed = 0;
    if (env == NULL || env->sink == NULL) {
        return;
    }
    text[0] = '\0';
    if (message != NULL) {
        va_list args;
        int n;
        va_start(args, message);
        n = vsnprintf(text, sizeof text, message, args);
        va_end(args);
        if (n < 0) {
            format_failed = 1;
            strncpy(text, message, sizeof text - 1);
            text[sizeof text - 1] = '\0';
            full_length = strlen(message);
        } else {
            full_length = (size_t)n;
        }
    }
    env->sink(env->context, instance_name, (int)status, category, text, full_length,
              format_failed);
}

/* The shim has exactly the standard's callback type: initialising an fmi2CallbackLogger with it
 * is a compile error (warnings are errors in build.rs) otherwise. */
typedef char orchestrator_fmi2_logger_has_the_fmi2CallbackLogger_type
    [sizeof((fmi2CallbackLogger){orchestrator_fmi2_logger}) ? 1 : -1];
