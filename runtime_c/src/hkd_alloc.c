/* hkd_alloc.c: the library's only allocation (one block per solver or controller). Kept in its own translation unit so that
 * tests/test_mpc.py (test_runtime_never_allocates_prints_or_exits, nm on every object in build/runtime) can verify
 * that no runtime object other than hkd_alloc.o references malloc, calloc, realloc or free. */
#include <stdlib.h>

#include "hkd_internal.h"
#include "hkd_controller_internal.h"

hkd_status hkd_mpc_new(const hkd_model* model, const hkd_settings* settings, hkd_mpc** out) {
  if (!model || !settings || !out) return HKD_ERR_NULL_ARGUMENT;
  *out = NULL;
  const size_t size = hkd_mpc_memory_size(model, settings);
  if (size == 0) return hkd_model_patterns(model, NULL) < 0 ? HKD_ERR_INVALID_MODEL : HKD_ERR_INVALID_SETTINGS;
  void* buffer = malloc(size);
  if (!buffer) return HKD_ERR_OUT_OF_MEMORY;
  hkd_status st = hkd_mpc_create(model, settings, buffer, size, out);
  if (st != HKD_SUCCESS) {
    free(buffer);
    return st;
  }
  (*out)->owned = buffer;
  return HKD_SUCCESS;
}

void hkd_mpc_free(hkd_mpc* mpc) {
  if (mpc) free(mpc->owned);
}

hkd_status hkd_controller_new(const hkd_model* model, const hkd_controller_config* config,
                              const hkd_segment* segments, int n_segments, hkd_controller** out) {
  if (!model || !config || !segments || !out) return HKD_ERR_NULL_ARGUMENT;
  *out = NULL;
  const size_t size = hkd_controller_memory_size(model, config, n_segments);
  if (size == 0) { /* the reason, as create gives it */
    hkd_controller* unused = NULL;
    unsigned char probe[1];
    return hkd_controller_create(model, config, segments, n_segments, probe, 0, &unused);
  }
  void* buffer = malloc(size);
  if (!buffer) return HKD_ERR_OUT_OF_MEMORY;
  hkd_status st = hkd_controller_create(model, config, segments, n_segments, buffer, size, out);
  if (st != HKD_SUCCESS) {
    free(buffer);
    return st;
  }
  (*out)->owned = buffer;
  return HKD_SUCCESS;
}

void hkd_controller_free(hkd_controller* controller) {
  if (controller) free(controller->owned);
}

