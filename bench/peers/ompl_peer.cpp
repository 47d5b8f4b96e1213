// ompl_peer: run OMPL 1.5 RRT* / Informed RRT* on rrtformer benchmark scenes.
//
//   ompl_peer SCENES.jsonl RESULTS.jsonl [--planners ompl_rrt_star,ompl_informed_rrt_star]
//             [--budget-ms MS] [--no-fork]
//
// One scene per input line (format: bench/peers/README.md); one result line per
// (scene, planner).  Validity semantics are re-implemented here to match
// src/planning/checker.rs exactly (closed cells, outside = blocked, exact
// segment check by recursive slab clipping widened by CONTACT_EPS = 1e-9).
//
// Seeding: OMPL's RNG seed can only be set once per process, before any RNG
// exists.  By default every (scene, planner) run is executed in a forked child
// process that calls ompl::RNG::setSeed(rng_seed) first, so each run is seeded
// once per process with its own scene's rng_seed (order independent).  With
// --no-fork everything runs in one process seeded once with the first scene's
// rng_seed.

#include <ompl/base/Goal.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <nlohmann/json.hpp>

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;
using json = nlohmann::json;

static constexpr double CONTACT_EPS = 1e-9;  // same as checker.rs

// ---------------------------------------------------------------------------
// Scene
// ---------------------------------------------------------------------------
struct Scene
{
    std::string family;
    json seed;  // echoed verbatim
    int dim = 2;
    std::array<long, 3> size{{1, 1, 1}};
    double resolution = 1.0;
    std::array<double, 3> origin{{0, 0, 0}};
    std::vector<uint8_t> blocked;
    std::array<double, 3> start{{0, 0, 0}};
    std::array<double, 3> goal{{0, 0, 0}};
    double step = 1.0;
    double goal_tolerance = 0.0;
    double goal_bias = 0.05;
    double budget_ms = 1000.0;
    std::uint64_t rng_seed = 0;
};

static Scene parseScene(const std::string &line)
{
    json j = json::parse(line);
    Scene s;
    s.family = j.value("family", std::string());
    s.seed = j.contains("seed") ? j["seed"] : json(nullptr);
    s.dim = j.at("dim").get<int>();
    if (s.dim != 2 && s.dim != 3)
        throw std::runtime_error("dim must be 2 or 3");
    auto sz = j.at("size");
    auto org = j.at("origin");
    auto st = j.at("start");
    auto gl = j.at("goal");
    if ((int)sz.size() != s.dim || (int)org.size() != s.dim || (int)st.size() != s.dim || (int)gl.size() != s.dim)
        throw std::runtime_error("size/origin/start/goal must have dim elements");
    long cells = 1;
    for (int a = 0; a < s.dim; ++a)
    {
        s.size[a] = sz[a].get<long>();
        if (s.size[a] <= 0)
            throw std::runtime_error("size must be positive");
        cells *= s.size[a];
        s.origin[a] = org[a].get<double>();
        s.start[a] = st[a].get<double>();
        s.goal[a] = gl[a].get<double>();
    }
    s.resolution = j.at("resolution").get<double>();
    if (!(s.resolution > 0.0) || !std::isfinite(s.resolution))
        throw std::runtime_error("resolution must be positive");
    const std::string &b = j.at("blocked").get_ref<const std::string &>();
    if ((long)b.size() != cells)
        throw std::runtime_error("blocked has " + std::to_string(b.size()) + " chars, expected " +
                                 std::to_string(cells));
    s.blocked.resize(cells);
    for (long i = 0; i < cells; ++i)
    {
        if (b[i] == '1')
            s.blocked[i] = 1;
        else if (b[i] == '0')
            s.blocked[i] = 0;
        else
            throw std::runtime_error("blocked must contain only '0'/'1'");
    }
    s.step = j.at("step").get<double>();
    s.goal_tolerance = j.at("goal_tolerance").get<double>();
    s.goal_bias = j.value("goal_bias", 0.05);
    s.budget_ms = j.value("budget_ms", 1000.0);
    s.rng_seed = j.value("rng_seed", (std::uint64_t)0);
    return s;
}

// ---------------------------------------------------------------------------
// Exact closed-cell checker (port of src/planning/checker.rs)
// ---------------------------------------------------------------------------
class GridChecker
{
public:
    explicit GridChecker(const Scene &s) : s_(s)
    {
        dim_ = s.dim;
        long stride = 1;
        for (int a = 0; a < dim_; ++a)
        {
            strides_[a] = stride;
            stride *= s.size[a];
        }
        invRes_ = 1.0 / s.resolution;
    }

    using P = std::array<double, 3>;

    P toCell(const double *w) const
    {
        P c{{0, 0, 0}};
        for (int a = 0; a < dim_; ++a)
            c[a] = (w[a] - s_.origin[a]) * invRes_;
        return c;
    }

    bool segmentFreeCells(const P &a, const P &b) const
    {
        for (int k = 0; k < dim_; ++k)
            if (!std::isfinite(a[k]) || !std::isfinite(b[k]))
                return false;
        return clipAxis(0, a, b, 0);
    }

    // World-coordinate API.
    bool pointFree(const double *w) const
    {
        P c = toCell(w);
        return segmentFreeCells(c, c);
    }
    bool segmentFree(const double *wa, const double *wb) const
    {
        return segmentFreeCells(toCell(wa), toCell(wb));
    }

private:
    bool clipAxis(int axis, const P &a, const P &b, long offset) const
    {
        double lo, hi;
        if (a[axis] <= b[axis])
        {
            lo = a[axis];
            hi = b[axis];
        }
        else
        {
            lo = b[axis];
            hi = a[axis];
        }
        // Cells j whose closed [j, j+1] meets the widened [lo, hi].
        const long first = (long)std::ceil(lo - CONTACT_EPS) - 1;
        const long last = (long)std::floor(hi + CONTACT_EPS);
        if (first < 0 || last >= s_.size[axis])
            return false;  // touches the outside of the map
        if (axis == dim_ - 1)
        {
            const long stride = strides_[axis];
            for (long j = first; j <= last; ++j)
                if (s_.blocked[offset + j * stride])
                    return false;
            return true;
        }
        const double delta = b[axis] - a[axis];
        for (long j = first; j <= last; ++j)
        {
            P ca, cb;
            if (std::fabs(delta) < 1e-12)
            {
                ca = a;
                cb = b;
            }
            else
            {
                const double t0 = ((double)j - CONTACT_EPS - a[axis]) / delta;
                const double t1 = ((double)j + 1.0 + CONTACT_EPS - a[axis]) / delta;
                const double tLo = std::max(std::min(t0, t1), 0.0);
                const double tHi = std::min(std::max(t0, t1), 1.0);
                if (tLo > tHi)
                    continue;
                ca = lerp(a, b, tLo);
                cb = lerp(a, b, tHi);
            }
            if (!clipAxis(axis + 1, ca, cb, offset + j * strides_[axis]))
                return false;
        }
        return true;
    }

    P lerp(const P &a, const P &b, double t) const
    {
        P p{{0, 0, 0}};
        for (int k = 0; k < dim_; ++k)
            p[k] = a[k] + t * (b[k] - a[k]);
        return p;
    }

    const Scene &s_;
    int dim_;
    std::array<long, 3> strides_{{1, 1, 1}};
    double invRes_;
};

static const double *vals(const ob::State *s)
{
    return s->as<ob::RealVectorStateSpace::StateType>()->values;
}

// ---------------------------------------------------------------------------
// OMPL adapters
// ---------------------------------------------------------------------------
class GridValidityChecker : public ob::StateValidityChecker
{
public:
    GridValidityChecker(const ob::SpaceInformationPtr &si, const GridChecker &g) : ob::StateValidityChecker(si), g_(g)
    {
    }
    bool isValid(const ob::State *state) const override
    {
        return g_.pointFree(vals(state));
    }

private:
    const GridChecker &g_;
};

// Exact segment check (no sampling, unlike DiscreteMotionValidator).
class GridMotionValidator : public ob::MotionValidator
{
public:
    GridMotionValidator(const ob::SpaceInformationPtr &si, const GridChecker &g) : ob::MotionValidator(si), g_(g)
    {
    }
    bool checkMotion(const ob::State *s1, const ob::State *s2) const override
    {
        bool ok = g_.segmentFree(vals(s1), vals(s2));
        if (ok)
            ++valid_;
        else
            ++invalid_;
        return ok;
    }
    // Not used by RRT*; provided for completeness: bisection for the longest
    // free prefix [0, t] of the segment (accurate to ~1e-9 of its length).
    bool checkMotion(const ob::State *s1, const ob::State *s2, std::pair<ob::State *, double> &lastValid) const override
    {
        if (checkMotion(s1, s2))
            return true;
        const double *a = vals(s1);
        const double *b = vals(s2);
        const unsigned d = si_->getStateDimension();
        double good = 0.0, bad = 1.0;
        std::vector<double> m(d);
        for (int it = 0; it < 30; ++it)
        {
            const double t = 0.5 * (good + bad);
            for (unsigned k = 0; k < d; ++k)
                m[k] = a[k] + t * (b[k] - a[k]);
            if (g_.segmentFree(a, m.data()))
                good = t;
            else
                bad = t;
        }
        if (lastValid.first != nullptr)
            si_->getStateSpace()->interpolate(s1, s2, good, lastValid.first);
        lastValid.second = good;
        return false;
    }

private:
    const GridChecker &g_;
};

// Goal: within goal_tolerance (<=) of the exact goal AND the final edge
// state -> goal is free under the exact segment check.  Sampleable (the exact
// goal point) so that goal biasing and informed sampling work.
class ExactEdgeGoal : public ob::GoalState
{
public:
    ExactEdgeGoal(const ob::SpaceInformationPtr &si, const GridChecker &g, const double *goal, double tol)
      : ob::GoalState(si), g_(g)
    {
        ob::ScopedState<> gs(si);
        for (unsigned k = 0; k < si->getStateDimension(); ++k)
            gs[k] = goal[k];
        setState(gs);
        setThreshold(tol);
        dim_ = si->getStateDimension();
        for (unsigned k = 0; k < dim_; ++k)
            goal_[k] = goal[k];
    }
    bool isSatisfied(const ob::State *st) const override
    {
        return isSatisfied(st, nullptr);
    }
    bool isSatisfied(const ob::State *st, double *distance) const override
    {
        const double d = distanceGoal(st);
        if (distance != nullptr)
            *distance = d;
        return d <= threshold_ && g_.segmentFree(vals(st), goal_.data());
    }
    const std::array<double, 3> &goalPoint() const
    {
        return goal_;
    }

private:
    const GridChecker &g_;
    std::array<double, 3> goal_{{0, 0, 0}};
    unsigned dim_;
};

// Expose RRTstar internals (protected members) read-only.
template <class Base>
class Exposed : public Base
{
public:
    using Base::Base;
    using Motion = typename Base::Motion;

    std::size_t numNodes() const
    {
        return this->nn_ ? this->nn_->size() : 0u;
    }

    // Best goal motion under OUR metric: tree cost + final edge to the exact
    // goal.  Returns nullptr when no goal motion exists.
    const Motion *bestByTotal(const double *goal, unsigned dim, double *total) const
    {
        const Motion *best = nullptr;
        double bestTotal = std::numeric_limits<double>::infinity();
        for (const Motion *m : this->goalMotions_)
        {
            const double *v = vals(m->state);
            double d2 = 0;
            for (unsigned k = 0; k < dim; ++k)
                d2 += (v[k] - goal[k]) * (v[k] - goal[k]);
            const double t = m->cost.value() + std::sqrt(d2);
            if (t < bestTotal)
            {
                bestTotal = t;
                best = m;
            }
        }
        *total = bestTotal;
        return best;
    }

    static std::vector<std::vector<double>> pathTo(const Motion *m, const double *goal, unsigned dim)
    {
        std::vector<std::vector<double>> rev;
        for (const Motion *it = m; it != nullptr; it = it->parent)
        {
            const double *v = vals(it->state);
            rev.emplace_back(v, v + dim);
        }
        std::reverse(rev.begin(), rev.end());
        std::vector<double> g(goal, goal + dim);
        if (rev.empty() || rev.back() != g)
            rev.push_back(g);  // final edge to EXACTLY the goal
        return rev;
    }
};

static double pathLength(const std::vector<std::vector<double>> &p)
{
    double L = 0;
    for (std::size_t i = 1; i < p.size(); ++i)
    {
        double d2 = 0;
        for (std::size_t k = 0; k < p[i].size(); ++k)
            d2 += (p[i][k] - p[i - 1][k]) * (p[i][k] - p[i - 1][k]);
        L += std::sqrt(d2);
    }
    return L;
}

// ---------------------------------------------------------------------------
// One run
// ---------------------------------------------------------------------------
template <class PlannerT>
static json runPlanner(const Scene &sc, const std::string &plannerName, double budgetMs)
{
    const unsigned dim = sc.dim;
    GridChecker grid(sc);

    auto space = std::make_shared<ob::RealVectorStateSpace>(dim);
    ob::RealVectorBounds bounds(dim);
    for (unsigned k = 0; k < dim; ++k)
    {
        bounds.setLow(k, sc.origin[k]);
        bounds.setHigh(k, sc.origin[k] + (double)sc.size[k] * sc.resolution);
    }
    space->setBounds(bounds);

    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(std::make_shared<GridValidityChecker>(si, grid));
    si->setMotionValidator(std::make_shared<GridMotionValidator>(si, grid));
    si->setup();

    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> start(space);
    for (unsigned k = 0; k < dim; ++k)
        start[k] = sc.start[k];
    pdef->addStartState(start);
    auto goal = std::make_shared<ExactEdgeGoal>(si, grid, sc.goal.data(), sc.goal_tolerance);
    pdef->setGoal(goal);
    auto obj = std::make_shared<ob::PathLengthOptimizationObjective>(si);
    // Path lengths are > 0, so "better than 0" is never reached: solve() runs
    // for the whole budget.
    obj->setCostThreshold(ob::Cost(0.0));
    pdef->setOptimizationObjective(obj);

    auto planner = std::make_shared<Exposed<PlannerT>>(si);
    planner->setRange(sc.step);
    planner->setGoalBias(sc.goal_bias);
    planner->setKNearest(false);  // radius-based rewiring, default rewire factor (1.1)
    planner->setProblemDefinition(pdef);
    planner->setup();

    using Clock = std::chrono::steady_clock;
    Clock::time_point t0;
    auto msSince = [&t0]() { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); };

    json history = json::array();
    json treeHistory = json::array();
    double bestTotal = std::numeric_limits<double>::infinity();
    std::vector<std::vector<double>> bestPath;
    double firstMs = -1.0;
    unsigned firstIters = 0;
    std::size_t firstNodes = 0;
    const double *gp = goal->goalPoint().data();

    auto consider = [&](double tms) {
        double tot;
        auto *m = planner->bestByTotal(gp, dim, &tot);
        if (m == nullptr)
            return;
        if (tot < bestTotal)
        {
            auto p = Exposed<PlannerT>::pathTo(m, gp, dim);
            const double L = pathLength(p);
            if (L < bestTotal)
            {
                bestTotal = L;
                bestPath = std::move(p);
                history.push_back({tms, L});
            }
        }
    };

    pdef->setIntermediateSolutionCallback(
        [&](const ob::Planner *, const std::vector<const ob::State *> &, const ob::Cost cost) {
            const double tms = msSince();
            if (firstMs < 0)
            {
                firstMs = tms;
                firstIters = planner->numIterations();
                firstNodes = planner->numNodes();
            }
            treeHistory.push_back({tms, cost.value()});
            consider(tms);
        });

    t0 = Clock::now();
    ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(budgetMs / 1000.0));
    const double planningMs = msSince();
    // Rewiring can lower the total of a goal vertex that is not OMPL's best
    // (OMPL ranks by tree cost only) without a callback: take it at the end.
    consider(planningMs);

    const bool success = !bestPath.empty();
    json out;
    out["family"] = sc.family;
    out["seed"] = sc.seed;
    out["planner"] = plannerName;
    out["success"] = success;
    out["time_to_first_solution_ms"] = success && firstMs >= 0 ? json(firstMs) : json(nullptr);
    out["initial_cost"] = success ? json(history.front()[1]) : json(nullptr);
    auto costAt = [&](double x) -> json {
        if (x > budgetMs)
            return nullptr;  // run did not last that long
        json best = nullptr;
        for (auto &h : history)
            if (h[0].get<double>() <= x)
                best = h[1];
        return best;
    };
    out["cost_at_100ms"] = costAt(100.0);
    out["cost_at_500ms"] = costAt(500.0);
    out["final_cost"] = success ? json(bestTotal) : json(nullptr);
    out["planning_time_ms"] = planningMs;
    out["nodes"] = planner->numNodes();
    out["iterations"] = planner->numIterations();
    out["cost_history"] = history;
    json path = json::array();
    for (auto &p : bestPath)
        path.push_back(p);
    out["path"] = path;
    // Extras (not in the shared schema): OMPL's own view.
    out["ompl_status"] = status.asString();
    out["iterations_at_first_solution"] = success ? json(firstIters) : json(nullptr);
    out["nodes_at_first_solution"] = success ? json(firstNodes) : json(nullptr);
    out["ompl_tree_cost_history"] = treeHistory;
    out["rng_seed"] = sc.rng_seed;

    if (success)
    {
        bool ok = true;
        for (std::size_t i = 1; i < bestPath.size(); ++i)
            if (!grid.segmentFree(bestPath[i - 1].data(), bestPath[i].data()))
                ok = false;
        std::vector<double> s0(sc.start.begin(), sc.start.begin() + dim), g0(gp, gp + dim);
        if (bestPath.front() != s0 || bestPath.back() != g0)
            ok = false;
        if (!ok)
            std::cerr << "ompl_peer: WARNING: output path for " << sc.family << " seed " << sc.seed.dump() << " ("
                      << plannerName << ") fails the exact segment check or endpoints\n";
        out["path_valid"] = ok;
    }
    return out;
}

static json runOne(const Scene &sc, const std::string &planner, double budgetMs)
{
    if (planner == "ompl_rrt_star")
        return runPlanner<og::RRTstar>(sc, planner, budgetMs);
    if (planner == "ompl_informed_rrt_star")
        return runPlanner<og::InformedRRTstar>(sc, planner, budgetMs);
    throw std::runtime_error("unknown planner " + planner);
}

static json failureLine(const Scene &sc, const std::string &planner, const std::string &err)
{
    json out;
    out["family"] = sc.family;
    out["seed"] = sc.seed;
    out["planner"] = planner;
    out["success"] = false;
    out["time_to_first_solution_ms"] = nullptr;
    out["initial_cost"] = nullptr;
    out["cost_at_100ms"] = nullptr;
    out["cost_at_500ms"] = nullptr;
    out["final_cost"] = nullptr;
    out["planning_time_ms"] = 0.0;
    out["nodes"] = nullptr;
    out["iterations"] = nullptr;
    out["cost_history"] = json::array();
    out["path"] = json::array();
    out["error"] = err;
    return out;
}

static std::uint_fast32_t omplSeed(std::uint64_t s)
{
    // OMPL ignores seed 0; fold 64-bit seeds into 32 bits.
    std::uint32_t v = (std::uint32_t)(s ^ (s >> 32));
    return v == 0 ? 0x9E3779B9u : v;
}

// Run in a forked child (fresh OMPL RNG seeded with the scene's rng_seed).
static json runForked(const Scene &sc, const std::string &planner, double budgetMs)
{
    int fds[2];
    if (pipe(fds) != 0)
        return failureLine(sc, planner, "pipe failed");
    std::fflush(nullptr);
    pid_t pid = fork();
    if (pid < 0)
    {
        close(fds[0]);
        close(fds[1]);
        return failureLine(sc, planner, "fork failed");
    }
    if (pid == 0)
    {
        close(fds[0]);
        std::string s;
        try
        {
            ompl::RNG::setSeed(omplSeed(sc.rng_seed));
            s = runOne(sc, planner, budgetMs).dump();
        }
        catch (const std::exception &e)
        {
            s = failureLine(sc, planner, e.what()).dump();
        }
        const char *p = s.data();
        std::size_t left = s.size();
        while (left > 0)
        {
            ssize_t w = write(fds[1], p, left);
            if (w <= 0)
                break;
            p += w;
            left -= (std::size_t)w;
        }
        close(fds[1]);
        _exit(0);
    }
    close(fds[1]);
    std::string buf;
    char tmp[65536];
    ssize_t r;
    while ((r = read(fds[0], tmp, sizeof tmp)) > 0)
        buf.append(tmp, (std::size_t)r);
    close(fds[0]);
    int wstatus = 0;
    waitpid(pid, &wstatus, 0);
    if (buf.empty())
        return failureLine(sc, planner, "child process died (status " + std::to_string(wstatus) + ")");
    return json::parse(buf);
}

// ---------------------------------------------------------------------------
// --self-test: the cases of src/planning/checker.rs tests, plus a random
// cross-check against dense point sampling.
// ---------------------------------------------------------------------------
static Scene gridScene(int dim, long n, double res, double org, const std::vector<std::array<long, 3>> &blocked)
{
    Scene s;
    s.dim = dim;
    long cells = 1;
    for (int a = 0; a < dim; ++a)
    {
        s.size[a] = n;
        s.origin[a] = org;
        cells *= n;
    }
    s.resolution = res;
    s.blocked.assign(cells, 0);
    for (auto &c : blocked)
        s.blocked[c[0] + n * c[1] + (dim == 3 ? n * n * c[2] : 0)] = 1;
    return s;
}

static int selfTest()
{
    int fails = 0;
    auto expect = [&](bool got, bool want, const char *what) {
        if (got != want)
        {
            std::cerr << "self-test FAILED: " << what << " (got " << got << ")\n";
            ++fails;
        }
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    {
        Scene s = gridScene(2, 10, 1.0, 0.0, {{{4, 4, 0}}});
        GridChecker c(s);
        double p1[] = {5, 5}, p2[] = {4, 4}, p3[] = {4.5, 5}, p4[] = {5.01, 5}, p5[] = {3.5, 3.5};
        expect(c.pointFree(p1), false, "corner (5,5)");
        expect(c.pointFree(p2), false, "corner (4,4)");
        expect(c.pointFree(p3), false, "edge (4.5,5)");
        expect(c.pointFree(p4), true, "(5.01,5)");
        expect(c.pointFree(p5), true, "(3.5,3.5)");
    }
    {
        Scene s = gridScene(2, 10, 1.0, 0.0, {});
        GridChecker c(s);
        double a[] = {0, 5}, b[] = {10, 5}, d[] = {-1, 5}, e[] = {nan, 5}, f[] = {0.001, 9.999}, g0[] = {5, 5},
               g1[] = {11, 5};
        expect(c.pointFree(a), false, "border x=0");
        expect(c.pointFree(b), false, "border x=10");
        expect(c.pointFree(d), false, "outside");
        expect(c.pointFree(e), false, "NaN");
        expect(c.pointFree(f), true, "near border inside");
        expect(c.segmentFree(g0, g1), false, "segment leaving the map");
    }
    {
        Scene s = gridScene(2, 10, 1.0, 0.0, {{{5, 4, 0}}, {{4, 5, 0}}});
        GridChecker c(s);
        double a[] = {3, 3}, b[] = {7, 7}, d[] = {6.5, 3.5}, e[] = {3.5, 6.5};
        expect(c.segmentFree(a, b), false, "diagonal through shared corner");
        expect(c.segmentFree(d, e), false, "anti-diagonal through shared corner");
        Scene s2 = gridScene(2, 10, 1.0, 0.0, {{{5, 5, 0}}});
        GridChecker c2(s2);
        double f[] = {3, 7}, g[] = {7, 3}, h[] = {3, 6.99}, k[] = {6.99, 3};
        expect(c2.segmentFree(f, g), false, "grazing a corner");
        expect(c2.segmentFree(h, k), true, "near miss of a corner");
        double m1[] = {1.5, 5}, m2[] = {8.5, 5}, n1[] = {6, 1.5}, n2[] = {6, 8.5}, o1[] = {1.5, 4.99}, o2[] = {8.5, 4.99};
        expect(c2.segmentFree(m1, m2), false, "along bottom edge");
        expect(c2.segmentFree(n1, n2), false, "along right edge");
        expect(c2.segmentFree(o1, o2), true, "just below the edge");
    }
    {
        std::vector<std::array<long, 3>> wall;
        for (long y = 0; y < 20; ++y)
            for (long z = 0; z < 20; ++z)
                wall.push_back({{10, y, z}});
        Scene s = gridScene(3, 20, 0.5, -5.0, wall);
        GridChecker c(s);
        double a[] = {-4.0, -3.0, 2.0}, b[] = {4.0, 3.3, -2.7}, b2[] = {-0.1, 3.3, -2.7};
        expect(c.segmentFree(a, b), false, "3D through wall");
        expect(c.segmentFree(a, b2), true, "3D before wall");
    }
    {
        // Random cross-check: whenever the exact check says free, every densely
        // sampled point must be free (the exact check may only be stricter).
        Scene s = gridScene(2, 30, 1.0, 0.0, {});
        std::uint64_t st = 12345;
        auto rnd = [&st]() {
            st = st * 6364136223846793005ULL + 1442695040888963407ULL;
            return (double)(st >> 11) / 9007199254740992.0;
        };
        for (auto &b : s.blocked)
            b = rnd() < 0.15;
        GridChecker c(s);
        long freeSegs = 0, stricter = 0, bad = 0;
        for (int i = 0; i < 20000; ++i)
        {
            double a[2] = {rnd() * 30, rnd() * 30};
            double b[2] = {a[0] + (rnd() - 0.5) * 8, a[1] + (rnd() - 0.5) * 8};
            if (i % 4 == 0)  // snap to the lattice to exercise exact contacts
                for (double *v : {a, b})
                    for (int k = 0; k < 2; ++k)
                        v[k] = std::round(v[k] * 2) / 2;
            const bool exact = c.segmentFree(a, b);
            bool sampled = true;
            for (int j = 0; j <= 2000 && sampled; ++j)
            {
                const double t = j / 2000.0;
                double q[2] = {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])};
                sampled = c.pointFree(q);
            }
            if (exact)
            {
                ++freeSegs;
                if (!sampled)
                    ++bad;
            }
            else if (sampled)
                ++stricter;
        }
        std::cerr << "self-test: random segments: " << freeSegs << " free, " << stricter
                  << " blocked only by the exact check (contacts missed by sampling), " << bad
                  << " free-but-sampled-blocked\n";
        expect(bad == 0, true, "exact check never less strict than dense sampling");
    }
    std::cerr << (fails == 0 ? "self-test: OK\n" : "self-test: FAILED\n");
    return fails == 0 ? 0 : 1;
}

static void usage()
{
    std::cerr << "usage: ompl_peer SCENES.jsonl RESULTS.jsonl [--planners ompl_rrt_star,ompl_informed_rrt_star] "
                 "[--budget-ms MS] [--no-fork]\n       ompl_peer --self-test\n";
}

int main(int argc, char **argv)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    std::vector<std::string> pos;
    std::vector<std::string> planners{"ompl_rrt_star", "ompl_informed_rrt_star"};
    double budgetOverride = -1.0;
    bool fork = true;
    for (int i = 1; i < argc; ++i)
    {
        std::string a = argv[i];
        if (a == "--planners" && i + 1 < argc)
        {
            planners.clear();
            std::stringstream ss(argv[++i]);
            std::string item;
            while (std::getline(ss, item, ','))
                if (!item.empty())
                    planners.push_back(item);
        }
        else if (a == "--budget-ms" && i + 1 < argc)
            budgetOverride = std::atof(argv[++i]);
        else if (a == "--self-test")
            return selfTest();
        else if (a == "--no-fork")
            fork = false;
        else if (a == "-h" || a == "--help")
        {
            usage();
            return 0;
        }
        else if (!a.empty() && a[0] == '-')
        {
            usage();
            return 2;
        }
        else
            pos.push_back(a);
    }
    if (pos.size() != 2)
    {
        usage();
        return 2;
    }
    for (auto &p : planners)
        if (p != "ompl_rrt_star" && p != "ompl_informed_rrt_star")
        {
            std::cerr << "ompl_peer: unknown planner '" << p << "'\n";
            return 2;
        }

    std::ifstream in(pos[0]);
    if (!in)
    {
        std::cerr << "ompl_peer: cannot read " << pos[0] << "\n";
        return 1;
    }
    std::ofstream out(pos[1]);
    if (!out)
    {
        std::cerr << "ompl_peer: cannot write " << pos[1] << "\n";
        return 1;
    }

    std::string line;
    long lineNo = 0;
    bool seeded = false;
    int failures = 0;
    while (std::getline(in, line))
    {
        ++lineNo;
        if (line.find_first_not_of(" \t\r\n") == std::string::npos)
            continue;
        Scene sc;
        try
        {
            sc = parseScene(line);
        }
        catch (const std::exception &e)
        {
            std::cerr << "ompl_peer: " << pos[0] << ":" << lineNo << ": bad scene: " << e.what() << "\n";
            ++failures;
            continue;
        }
        const double budget = budgetOverride > 0 ? budgetOverride : sc.budget_ms;
        for (auto &p : planners)
        {
            json res;
            if (fork)
                res = runForked(sc, p, budget);
            else
            {
                if (!seeded)
                {
                    ompl::RNG::setSeed(omplSeed(sc.rng_seed));
                    seeded = true;
                }
                try
                {
                    res = runOne(sc, p, budget);
                }
                catch (const std::exception &e)
                {
                    res = failureLine(sc, p, e.what());
                }
            }
            if (res.contains("error"))
            {
                std::cerr << "ompl_peer: " << sc.family << " seed " << sc.seed.dump() << " " << p << ": "
                          << res["error"].get<std::string>() << "\n";
                ++failures;
            }
            out << res.dump() << "\n";
            out.flush();
            std::cerr << "ompl_peer: " << sc.family << " seed " << sc.seed.dump() << " " << p
                      << " success=" << res["success"] << " first_ms=" << res["time_to_first_solution_ms"]
                      << " final_cost=" << res["final_cost"] << "\n";
        }
    }
    return failures == 0 ? 0 : 1;
}
