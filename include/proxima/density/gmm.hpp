// proxima/density/gmm.hpp: a full-covariance Gaussian mixture in dimension D, its log-density, and the
// analytic gradient and Hessian of the log-density.
//
//   p(x) = sum_k w_k N(x; mu_k, Sigma_k),   g(x) = d log p / dx,   H(x) = d2 log p / dx2
//
// density/gmm_model.hpp      GmmModel<S, D>: the components and their derived quantities (Cholesky
//                            factors, precisions, log-coefficients, evaluation chunks); draw
// density/gmm_evaluation.hpp GmmData<S, D> and log_pdf, log_pdf_gradient, log_pdf_hessian and the
//                            -log p costs of the OCP (neg_log_pdf_*)
#pragma once

#include "proxima/density/gmm_evaluation.hpp"
#include "proxima/density/gmm_model.hpp"
