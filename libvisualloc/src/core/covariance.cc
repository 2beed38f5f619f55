#include "visualloc/core/covariance.h"

namespace visualloc {

Cov6 planarToCov6(const Cov3& c, double unobserved_variance) {
  Cov6 out = Cov6::Zero();
  const int idx[3] = {kCovX, kCovY, kCovRotZ};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(idx[i], idx[j]) = c(i, j);
  out(kCovZ, kCovZ) = unobserved_variance;
  out(kCovRotX, kCovRotX) = unobserved_variance;
  out(kCovRotY, kCovRotY) = unobserved_variance;
  return out;
}

Cov3 cov6ToPlanar(const Cov6& c) {
  const int idx[3] = {kCovX, kCovY, kCovRotZ};
  Cov3 out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = c(idx[i], idx[j]);
  return out;
}

}  // namespace visualloc
