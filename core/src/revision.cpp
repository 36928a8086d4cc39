#include "imgiv/core/revision.h"

#include <atomic>

namespace imgiv {

Revision newRevision() {
  static std::atomic<Revision> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace imgiv
