#include "persuade/analysis/anova.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Dense>

#include "persuade/core/error.hpp"
#include "stats_numeric.hpp"

namespace persuade::analysis {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// An InputError about the design that knows which column (factor name) and,
// when it is about one observation, which one: the DataTable entry point
// turns that into file:line:column.
class DesignError : public InputError {
 public:
  DesignError(std::string column, std::optional<std::size_t> observation, const std::string& what)
      : InputError(what), column_(std::move(column)), observation_(observation) {}
  const std::string& column() const { return column_; }
  std::optional<std::size_t> observation() const { return observation_; }

 private:
  std::string column_;
  std::optional<std::size_t> observation_;
};

// A factor with its levels (in order of first appearance) and integer codes.
struct CodedFactor {
  std::string name;
  std::vector<std::string> levels;
  std::vector<int> code;
  Index level_count() const { return static_cast<Index>(levels.size()); }
};

CodedFactor code_factor(const Factor& factor, std::size_t n, bool need_two_levels = true) {
  if (factor.values.size() != n) {
    throw InputError("factor '" + factor.name + "' has " + std::to_string(factor.values.size()) +
                     " values for " + std::to_string(n) + " observations");
  }
  CodedFactor coded{factor.name, {}, std::vector<int>(n)};
  std::unordered_map<std::string, int> index;
  for (std::size_t i = 0; i < n; ++i) {
    auto [it, inserted] = index.emplace(factor.values[i], static_cast<int>(coded.levels.size()));
    if (inserted) coded.levels.push_back(factor.values[i]);
    coded.code[i] = it->second;
  }
  if (need_two_levels && coded.levels.size() < 2) {
    throw DesignError(factor.name, std::nullopt,
                      "factor '" + factor.name + "' has only one level" +
                          (coded.levels.empty() ? std::string() : " ('" + coded.levels[0] + "')") +
                          "; an ANOVA factor needs at least two");
  }
  return coded;
}

void require_finite_response(std::span<const double> y) {
  if (y.empty()) throw InputError("no observations");
  for (double v : y) {
    if (!std::isfinite(v)) throw InputError("the response must be finite numbers");
  }
}

// Terms of a full factorial on k factors as bit masks, in R's order: main
// effects, then two-way interactions in lexicographic order, and so on.
std::vector<unsigned> factorial_terms(std::size_t k) {
  std::vector<unsigned> terms;
  for (unsigned m = 1; m < (1u << k); ++m) terms.push_back(m);
  std::stable_sort(terms.begin(), terms.end(), [](unsigned a, unsigned b) {
    const int pa = std::popcount(a), pb = std::popcount(b);
    if (pa != pb) return pa < pb;
    // lexicographic by factor index: lower bits first
    for (unsigned bit = 1; bit; bit <<= 1) {
      if ((a & bit) != (b & bit)) return (a & bit) != 0;
    }
    return false;
  });
  return terms;
}

std::string term_name(unsigned mask, const std::vector<const CodedFactor*>& factors) {
  std::string name;
  for (std::size_t f = 0; f < factors.size(); ++f) {
    if (mask & (1u << f)) name += (name.empty() ? "" : ":") + factors[f]->name;
  }
  return name;
}

// Sum-to-zero (contr.sum) columns of one factor over the given rows: level j
// < L−1 → indicator of j, last level → −1 in every column.
MatrixXd sum_contrast(const CodedFactor& f, Index rows, const std::vector<int>& code) {
  MatrixXd m = MatrixXd::Zero(rows, f.level_count() - 1);
  for (Index i = 0; i < rows; ++i) {
    const int c = code[static_cast<std::size_t>(i)];
    if (c == f.level_count() - 1) {
      m.row(i).setConstant(-1.0);
    } else {
      m(i, c) = 1.0;
    }
  }
  return m;
}

// Columns of a term: row-wise products of its factors' contrast columns.
MatrixXd term_columns(unsigned mask, const std::vector<MatrixXd>& contrasts, Index rows) {
  MatrixXd block = MatrixXd::Ones(rows, 1);
  for (std::size_t f = 0; f < contrasts.size(); ++f) {
    if (!(mask & (1u << f))) continue;
    const MatrixXd& c = contrasts[f];
    MatrixXd next(rows, block.cols() * c.cols());
    for (Index a = 0; a < block.cols(); ++a) {
      for (Index b = 0; b < c.cols(); ++b)
        next.col(a * c.cols() + b) = block.col(a).cwiseProduct(c.col(b));
    }
    block = std::move(next);
  }
  return block;
}

// A model: intercept plus the columns of some terms.
MatrixXd model_matrix(const std::vector<unsigned>& terms,
                      const std::vector<MatrixXd>& blocks_by_term,
                      const std::vector<unsigned>& all_terms, Index rows) {
  Index cols = 1;
  for (unsigned t : terms) {
    const auto k = static_cast<std::size_t>(std::find(all_terms.begin(), all_terms.end(), t) -
                                            all_terms.begin());
    cols += blocks_by_term[k].cols();
  }
  MatrixXd x(rows, cols);
  x.col(0).setOnes();
  Index at = 1;
  for (unsigned t : terms) {
    const auto k = static_cast<std::size_t>(std::find(all_terms.begin(), all_terms.end(), t) -
                                            all_terms.begin());
    x.middleCols(at, blocks_by_term[k].cols()) = blocks_by_term[k];
    at += blocks_by_term[k].cols();
  }
  return x;
}

struct Fit {
  Index rank = 0;
  MatrixXd fitted;
};

// Least squares by column-pivoting Householder QR (rank-revealing, no
// normal equations). The fitted values are the projection of y onto the
// first rank() pivoted columns, Q_r Q_rᵀ y, applied twice (the second pass on
// the residual refines the first). Eigen's solve() is not used: it decides
// the rank with its own, far smaller threshold and turns an aliased column
// (an empty cell in a Type I model) into huge, meaningless coefficients.
Fit least_squares(const MatrixXd& x, const MatrixXd& y) {
  Eigen::ColPivHouseholderQR<MatrixXd> qr(x);
  qr.setThreshold(1e-10);
  const Index rank = qr.rank();
  const auto project = [&](const MatrixXd& v) {
    MatrixXd coefficients = qr.householderQ().transpose() * v;
    coefficients.bottomRows(coefficients.rows() - rank).setZero();
    return MatrixXd(qr.householderQ() * coefficients);
  };
  MatrixXd fitted = project(y);
  fitted += project(y - fitted);
  return {rank, std::move(fitted)};
}

double squared_norm_compensated(const MatrixXd& m) {
  detail::CompensatedSum s;
  for (Index j = 0; j < m.cols(); ++j) {
    for (Index i = 0; i < m.rows(); ++i) s.add(m(i, j) * m(i, j));
  }
  return s.value();
}

void finish_effect(AnovaEffect& e) {
  e.ms = e.ss / e.df;
  e.ms_error = e.ss_error / e.df_error;
  e.F = e.ms / e.ms_error;
  if (e.ms_error == 0) e.F = e.ms == 0 ? std::nan("") : HUGE_VAL;
  e.p = detail::f_upper_tail(e.F, e.df, e.df_error);
  e.partial_eta_sq = e.ss / (e.ss + e.ss_error);
}

// Mixed-radix index of the cell of observation i over `factors`.
std::size_t cell_of(const std::vector<const CodedFactor*>& factors, std::size_t i) {
  std::size_t cell = 0;
  for (const CodedFactor* f : factors)
    cell = cell * f->levels.size() + static_cast<std::size_t>(f->code[i]);
  return cell;
}

std::string describe_cell(const std::vector<const CodedFactor*>& factors, std::size_t cell) {
  std::vector<std::string> parts(factors.size());
  for (std::size_t k = factors.size(); k-- > 0;) {
    const std::size_t levels = factors[k]->levels.size();
    parts[k] = factors[k]->name + "=" + factors[k]->levels[cell % levels];
    cell /= levels;
  }
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : ", ") + p;
  return out;
}

std::size_t cell_count(const std::vector<const CodedFactor*>& factors) {
  std::size_t cells = 1;
  for (const CodedFactor* f : factors) cells *= f->levels.size();
  return cells;
}

void require_every_cell(const std::vector<const CodedFactor*>& factors, std::size_t n,
                        const std::string& why) {
  std::vector<std::size_t> count(cell_count(factors), 0);
  for (std::size_t i = 0; i < n; ++i) ++count[cell_of(factors, i)];
  for (std::size_t c = 0; c < count.size(); ++c) {
    if (count[c] == 0) {
      throw DesignError(factors.front()->name, std::nullopt,
                        "no observations for " + describe_cell(factors, c) + "; " + why);
    }
  }
}

std::vector<double> centred(std::span<const double> y) {
  const double m = detail::mean(y);
  std::vector<double> out(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) out[i] = y[i] - m;
  return out;
}

// Between-subjects effects of `terms` for responses `z` (rows = units,
// columns = independent responses whose SS add up, as the orthonormal
// within-subject contrasts of a repeated-measures stratum).
struct StratumResult {
  std::vector<AnovaEffect> effects;  // one per term (df > 0), plus the intercept when asked
  double ss_error = 0;
  double df_error = 0;
  Index rank_full = 0;
};

StratumResult fit_stratum(const MatrixXd& z, const std::vector<const CodedFactor*>& factors,
                          const std::vector<std::vector<int>>& codes, SsType type,
                          bool test_intercept) {
  const Index rows = z.rows();
  std::vector<MatrixXd> contrasts;
  for (std::size_t f = 0; f < factors.size(); ++f)
    contrasts.push_back(sum_contrast(*factors[f], rows, codes[f]));
  const std::vector<unsigned> terms = factorial_terms(factors.size());
  std::vector<MatrixXd> blocks;
  for (unsigned t : terms) blocks.push_back(term_columns(t, contrasts, rows));

  const MatrixXd x_full = model_matrix(terms, blocks, terms, rows);
  const Fit full = least_squares(x_full, z);
  StratumResult out;
  out.rank_full = full.rank;
  out.ss_error = squared_norm_compensated(z - full.fitted);
  out.df_error = static_cast<double>(rows - full.rank) * static_cast<double>(z.cols());

  const auto add_effect = [&](const std::string& name, const Fit& with, const Fit& without) {
    const Index df = with.rank - without.rank;
    if (df <= 0) return;  // aliased away (Type I with empty cells)
    AnovaEffect e;
    e.source = name;
    e.df = static_cast<double>(df) * static_cast<double>(z.cols());
    e.ss = squared_norm_compensated(with.fitted - without.fitted);
    e.ss_error = out.ss_error;
    e.df_error = out.df_error;
    out.effects.push_back(e);
  };

  if (test_intercept) {
    // Type III test of the intercept: the full model against the model
    // without its constant column.
    const Fit without = least_squares(x_full.rightCols(x_full.cols() - 1), z);
    add_effect("", full, without);
  }
  if (type == SsType::type1) {
    Fit previous = least_squares(model_matrix({}, blocks, terms, rows), z);
    for (std::size_t k = 0; k < terms.size(); ++k) {
      const std::vector<unsigned> upto(terms.begin(),
                                       terms.begin() + static_cast<std::ptrdiff_t>(k + 1));
      Fit current = least_squares(model_matrix(upto, blocks, terms, rows), z);
      add_effect(term_name(terms[k], factors), current, previous);
      previous = std::move(current);
    }
    return out;
  }
  for (unsigned t : terms) {
    std::vector<unsigned> others;
    for (unsigned u : terms) {
      if (u == t) continue;
      // Type II keeps only the terms that do not contain t (marginality);
      // Type III keeps every other term.
      if (type == SsType::type2 && (u & t) == t) continue;
      others.push_back(u);
    }
    std::vector<unsigned> with = others;
    with.push_back(t);
    const Fit without_fit = least_squares(model_matrix(others, blocks, terms, rows), z);
    const Fit with_fit =
        type == SsType::type3 ? full : least_squares(model_matrix(with, blocks, terms, rows), z);
    add_effect(term_name(t, factors), with_fit, without_fit);
  }
  return out;
}

}  // namespace

AnovaResult one_way_anova(std::span<const double> y, const Factor& group) {
  require_finite_response(y);
  const CodedFactor g = code_factor(group, y.size());
  const std::size_t k = g.levels.size();
  std::vector<std::vector<double>> by_group(k);
  for (std::size_t i = 0; i < y.size(); ++i)
    by_group[static_cast<std::size_t>(g.code[i])].push_back(y[i]);
  if (y.size() <= k) {
    throw InputError("one-way ANOVA: no residual degrees of freedom (" + std::to_string(y.size()) +
                     " observations in " + std::to_string(k) + " groups)");
  }
  // Group means and the grand mean by two compensated passes; both sums
  // of squares are taken about those means, so a large common offset in
  // the data (NIST SmLs: 13 constant leading digits) cancels exactly.
  const double grand = detail::mean(y);
  detail::CompensatedSum between;
  detail::CompensatedSum within;
  for (const auto& values : by_group) {
    const double m = detail::mean(values);
    const double d = m - grand;
    between.add(static_cast<double>(values.size()) * d * d);
    within.add(detail::sum_sq_about(values, m));
  }
  AnovaEffect e;
  e.source = group.name;
  e.df = static_cast<double>(k - 1);
  e.df_error = static_cast<double>(y.size() - k);
  e.ss = between.value();
  e.ss_error = within.value();
  finish_effect(e);
  e.generalized_eta_sq = e.partial_eta_sq;
  AnovaResult r;
  r.effects.push_back(e);
  r.ss_type = SsType::type1;
  r.observations = y.size();
  r.df_residual = e.df_error;
  r.ss_residual = e.ss_error;
  return r;
}

AnovaResult factorial_anova(std::span<const double> y, std::span<const Factor> factors,
                            SsType ss_type) {
  require_finite_response(y);
  if (factors.empty() || factors.size() > 4) {
    throw InputError("a factorial ANOVA takes 1 to 4 between-subjects factors, got " +
                     std::to_string(factors.size()));
  }
  std::vector<CodedFactor> coded;
  for (const Factor& f : factors) coded.push_back(code_factor(f, y.size()));
  std::vector<const CodedFactor*> pointers;
  std::vector<std::vector<int>> codes;
  for (const auto& c : coded) {
    pointers.push_back(&c);
    codes.push_back(c.code);
  }
  if (ss_type != SsType::type1) {
    require_every_cell(pointers, y.size(),
                       "Type " + std::to_string(static_cast<int>(ss_type)) +
                           " sums of squares need every cell of the design");
  }
  const std::vector<double> yc = centred(y);
  const MatrixXd z = Eigen::Map<const VectorXd>(yc.data(), static_cast<Index>(yc.size()));
  StratumResult s = fit_stratum(z, pointers, codes, ss_type, false);
  if (!(s.df_error > 0)) {
    throw InputError("no residual degrees of freedom (" + std::to_string(y.size()) +
                     " observations for " + std::to_string(s.rank_full) + " model parameters)");
  }
  AnovaResult r;
  for (auto& e : s.effects) {
    finish_effect(e);
    e.generalized_eta_sq = e.partial_eta_sq;
    r.effects.push_back(e);
  }
  r.ss_type = ss_type;
  r.observations = y.size();
  r.df_residual = s.df_error;
  r.ss_residual = s.ss_error;
  return r;
}

namespace {

// Orthonormal contrasts of a factor with L levels: L × (L − 1), columns
// orthogonal to the constant and to each other (from QR of [1, contr.sum]).
MatrixXd orthonormal_contrasts(Index levels) {
  MatrixXd basis(levels, levels);
  basis.col(0).setOnes();
  for (Index j = 0; j + 1 < levels; ++j) {
    basis.col(j + 1).setZero();
    basis(j, j + 1) = 1;
    basis(levels - 1, j + 1) = -1;
  }
  Eigen::HouseholderQR<MatrixXd> qr(basis);
  const MatrixXd q = qr.householderQ() * MatrixXd::Identity(levels, levels);
  return q.rightCols(levels - 1);
}

MatrixXd kronecker(const MatrixXd& a, const MatrixXd& b) {
  MatrixXd out(a.rows() * b.rows(), a.cols() * b.cols());
  for (Index i = 0; i < a.rows(); ++i) {
    for (Index j = 0; j < a.cols(); ++j)
      out.block(i * b.rows(), j * b.cols(), b.rows(), b.cols()) = a(i, j) * b;
  }
  return out;
}

// Greenhouse–Geisser ε from the error covariance of a stratum's contrasts.
double greenhouse_geisser(const MatrixXd& covariance) {
  const double p = static_cast<double>(covariance.rows());
  const double trace = covariance.trace();
  const double trace_sq = (covariance * covariance).trace();
  return trace * trace / (p * trace_sq);
}

}  // namespace

AnovaResult repeated_measures_anova(std::span<const double> y,
                                    const RepeatedMeasuresDesign& design) {
  require_finite_response(y);
  const std::size_t n = y.size();
  if (design.within.empty() || design.within.size() > 4 || design.between.size() > 3) {
    throw InputError("repeated measures take 1 to 4 within and 0 to 3 between factors");
  }
  const CodedFactor subject = code_factor(design.subject, n, false);
  std::vector<CodedFactor> within, between;
  for (const Factor& f : design.within) within.push_back(code_factor(f, n));
  for (const Factor& f : design.between) between.push_back(code_factor(f, n));
  std::vector<const CodedFactor*> within_ptrs, between_ptrs;
  for (const auto& f : within) within_ptrs.push_back(&f);
  for (const auto& f : between) between_ptrs.push_back(&f);

  const std::size_t subjects = subject.levels.size();
  const std::size_t cells = cell_count(within_ptrs);
  // Cell means per subject (several observations of a cell are averaged).
  std::vector<detail::CompensatedSum> sums(subjects * cells);
  std::vector<std::size_t> counts(subjects * cells, 0);
  const std::vector<double> yc = centred(y);
  std::vector<std::size_t> first_row(subjects, n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(subject.code[i]);
    const std::size_t at = s * cells + cell_of(within_ptrs, i);
    sums[at].add(yc[i]);
    ++counts[at];
    if (first_row[s] == n) first_row[s] = i;
    for (const CodedFactor& b : between) {
      if (b.code[i] != b.code[first_row[s]]) {
        throw DesignError(b.name, i,
                          "between-subjects factor '" + b.name + "' changes within subject '" +
                              subject.levels[s] + "' ('" +
                              b.levels[static_cast<std::size_t>(b.code[first_row[s]])] +
                              "', then '" + b.levels[static_cast<std::size_t>(b.code[i])] + "')");
      }
    }
  }
  MatrixXd cell_means(static_cast<Index>(subjects), static_cast<Index>(cells));
  for (std::size_t s = 0; s < subjects; ++s) {
    for (std::size_t c = 0; c < cells; ++c) {
      if (counts[s * cells + c] == 0) {
        throw DesignError(design.subject.name, first_row[s],
                          "subject '" + subject.levels[s] + "' has no observation for " +
                              describe_cell(within_ptrs, c) +
                              "; repeated measures need every subject in every within cell");
      }
      cell_means(static_cast<Index>(s), static_cast<Index>(c)) =
          sums[s * cells + c].value() / static_cast<double>(counts[s * cells + c]);
    }
  }
  // Between-subjects codes per subject.
  std::vector<std::vector<int>> subject_codes;
  std::vector<CodedFactor> between_by_subject;
  for (const CodedFactor& b : between) {
    CodedFactor per_subject{b.name, b.levels, std::vector<int>(subjects)};
    for (std::size_t s = 0; s < subjects; ++s) per_subject.code[s] = b.code[first_row[s]];
    between_by_subject.push_back(std::move(per_subject));
  }
  std::vector<const CodedFactor*> between_subject_ptrs;
  for (const auto& b : between_by_subject) {
    between_subject_ptrs.push_back(&b);
    subject_codes.push_back(b.code);
  }
  if (!between_by_subject.empty()) {
    require_every_cell(between_subject_ptrs, subjects,
                       "the between-subjects part (Type III) needs subjects in every cell");
  }
  const std::size_t between_cells = cell_count(between_subject_ptrs);
  if (subjects <= between_cells) {
    throw DesignError(design.subject.name, std::nullopt,
                      "repeated measures need more subjects (" + std::to_string(subjects) +
                          ") than between-subjects cells (" + std::to_string(between_cells) + ")");
  }

  // Strata: the between-subjects stratum (contrast 1/√c) and one per within
  // term (Kronecker product of orthonormal contrasts of its factors).
  const std::vector<unsigned> within_terms = factorial_terms(within.size());
  std::vector<unsigned> strata{0u};
  strata.insert(strata.end(), within_terms.begin(), within_terms.end());
  std::vector<AnovaEffect> all;
  double total_error_ss = 0;
  for (unsigned stratum : strata) {
    MatrixXd contrast = MatrixXd::Ones(1, 1);
    for (std::size_t f = 0; f < within.size(); ++f) {
      const Index levels = within[f].level_count();
      const MatrixXd part = (stratum & (1u << f))
                                ? orthonormal_contrasts(levels)
                                : MatrixXd(MatrixXd::Constant(
                                      levels, 1, 1.0 / std::sqrt(static_cast<double>(levels))));
      contrast = kronecker(contrast, part);
    }
    const MatrixXd z = cell_means * contrast;
    StratumResult s;
    if (between_by_subject.empty()) {
      // Intercept only: SS = n ||z̄||², error about the column means.
      s.rank_full = 1;
      const VectorXd mean = z.colwise().mean();
      s.ss_error = squared_norm_compensated(z.rowwise() - mean.transpose());
      s.df_error = static_cast<double>(subjects - 1) * static_cast<double>(z.cols());
      AnovaEffect e;
      e.df = static_cast<double>(z.cols());
      e.ss = static_cast<double>(subjects) * mean.squaredNorm();
      e.ss_error = s.ss_error;
      e.df_error = s.df_error;
      s.effects.push_back(e);
    } else {
      s = fit_stratum(z, between_subject_ptrs, subject_codes, SsType::type3, true);
    }
    total_error_ss += s.ss_error;
    const std::string within_name = term_name(stratum, within_ptrs);
    const MatrixXd residual_cov = [&] {
      if (between_by_subject.empty()) {
        const MatrixXd centred_z = z.rowwise() - z.colwise().mean();
        return MatrixXd(centred_z.transpose() * centred_z);
      }
      // Error SSCP of the between-subjects model.
      std::vector<MatrixXd> contrasts;
      for (std::size_t f = 0; f < between_by_subject.size(); ++f) {
        contrasts.push_back(sum_contrast(between_by_subject[f], z.rows(), subject_codes[f]));
      }
      const std::vector<unsigned> terms = factorial_terms(between_by_subject.size());
      std::vector<MatrixXd> blocks;
      for (unsigned t : terms) blocks.push_back(term_columns(t, contrasts, z.rows()));
      const MatrixXd e = z - least_squares(model_matrix(terms, blocks, terms, z.rows()), z).fitted;
      return MatrixXd(e.transpose() * e);
    }();
    const double error_df_subjects =
        static_cast<double>(subjects) - static_cast<double>(s.rank_full);
    for (AnovaEffect& e : s.effects) {
      if (stratum == 0 && e.source.empty()) continue;  // the grand mean
      e.source = e.source.empty() ? within_name
                                  : (within_name.empty() ? e.source : e.source + ":" + within_name);
      finish_effect(e);
      if (stratum != 0) {
        e.within = true;
        const double p = static_cast<double>(z.cols());
        e.gg_epsilon = p == 1 ? 1.0 : greenhouse_geisser(residual_cov / error_df_subjects);
        // Huynh–Feldt with Lecoutre's (1991) correction, as car and afex.
        e.hf_epsilon = p == 1 ? 1.0
                              : ((error_df_subjects + 1) * p * e.gg_epsilon - 2) /
                                    (p * (error_df_subjects - p * e.gg_epsilon));
        e.p_gg = detail::f_upper_tail(e.F, e.df * e.gg_epsilon, e.df_error * e.gg_epsilon);
        const double hf = std::min(1.0, e.hf_epsilon);
        e.p_hf = detail::f_upper_tail(e.F, e.df * hf, e.df_error * hf);
      }
      all.push_back(e);
    }
  }
  for (AnovaEffect& e : all) e.generalized_eta_sq = e.ss / (e.ss + total_error_ss);
  AnovaResult r;
  r.effects = std::move(all);
  r.ss_type = SsType::type3;
  r.observations = n;
  r.subjects = subjects;
  return r;
}

AnovaResult anova(const DataTable& table, const AnovaSpec& spec) {
  if (table.row_count() == 0) {
    throw InputError(SourceLocation{table.source_name(), {}, {}}, "no data rows after the header");
  }
  if (spec.between.empty() && spec.within.empty()) {
    throw InputError("name at least one between-subjects or within-subjects factor");
  }
  // Location-free statistics: deviations from the first value, taken in
  // extended precision, keep the digits that constant leading digits cost.
  const std::vector<double> y = table.centred_numbers(spec.dv).deviations;
  const auto read_factors = [&](const std::vector<std::string>& names) {
    std::vector<Factor> factors;
    for (const auto& name : names) factors.push_back(Factor{name, table.texts(name)});
    return factors;
  };
  try {
    if (spec.within.empty()) {
      if (!spec.subject.empty()) table.require_column(spec.subject);
      const std::vector<Factor> between = read_factors(spec.between);
      return factorial_anova(y, between, spec.ss_type);
    }
    if (spec.subject.empty()) throw InputError("within-subjects factors need a subject column");
    RepeatedMeasuresDesign design{Factor{spec.subject, table.texts(spec.subject)},
                                  read_factors(spec.within), read_factors(spec.between)};
    return repeated_measures_anova(y, design);
  } catch (const DesignError& e) {
    const std::size_t column = table.require_column(e.column());
    throw InputError(
        e.observation() ? table.location(*e.observation(), column) : table.header_location(column),
        e.message());
  } catch (const Error& e) {
    if (!e.location().file.empty()) throw;
    throw InputError(SourceLocation{table.source_name(), {}, {}}, e.message());
  }
}

}  // namespace persuade::analysis
