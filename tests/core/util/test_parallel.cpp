// disstab::parallel_for on a stabilizer's own WorkerPool (src/util): every
// index exactly once, on the pool's threads and the caller's, the first
// exception back in the caller, nested loops on their own thread, and no
// pool at all outside a ScopedWorkerPool. And the assumption that lets the
// core leave OpenCV's process-wide thread count alone: the OpenCV calls
// whose splitting could matter (DIS) give the same result at any count.

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "util/parallel_for.hpp"
#include "util/worker_pool.hpp"

namespace disstab {
namespace {

TEST(WorkerPool, EveryIndexOnceForEveryStripeCount) {
    for (int threads : {1, 2, 3, 5}) {
        WorkerPool pool(threads);
        EXPECT_EQ(pool.threads(), threads);
        const ScopedWorkerPool scope(&pool);
        for (double nstripes : {-1.0, 1.0, 3.0, 7.0, 1000.0}) {
            std::vector<std::atomic<int>> hits(97);
            parallel_for(
                cv::Range(3, 100),
                [&](const cv::Range& r) {
                    for (int i = r.start; i < r.end; ++i) hits[std::size_t(i - 3)]++;
                },
                nstripes);
            for (const auto& h : hits)
                EXPECT_EQ(h.load(), 1) << threads << " threads, " << nstripes;
        }
    }
}

TEST(WorkerPool, UsesItsWorkersAndTheCaller) {
    WorkerPool pool(3);
    const ScopedWorkerPool scope(&pool);
    std::mutex m;
    std::set<std::thread::id> ids;
    // Repeated: one call may by chance be finished by fewer threads.
    for (int round = 0; round < 50 && ids.size() < 3; ++round)
        parallel_for(
            cv::Range(0, 64),
            [&](const cv::Range&) {
                std::this_thread::sleep_for(std::chrono::microseconds(200));
                const std::lock_guard<std::mutex> g(m);
                ids.insert(std::this_thread::get_id());
            },
            64);
    EXPECT_EQ(ids.size(), 3u);
}

TEST(WorkerPool, NoScopeRunsOnTheCallerInOneCall) {
    int calls = 0;
    std::thread::id who;
    parallel_for(
        cv::Range(0, 10),
        [&](const cv::Range& r) {
            ++calls;
            who = std::this_thread::get_id();
            EXPECT_EQ(r, cv::Range(0, 10));
        },
        10);
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(who, std::this_thread::get_id());
}

TEST(WorkerPool, ScopeIsPerThreadAndRestored) {
    WorkerPool a(2), b(2);
    {
        const ScopedWorkerPool outer(&a);
        {
            const ScopedWorkerPool inner(&b);
            EXPECT_EQ(ScopedWorkerPool::current(), &b);
            std::thread([] { EXPECT_EQ(ScopedWorkerPool::current(), nullptr); }).join();
        }
        EXPECT_EQ(ScopedWorkerPool::current(), &a);
    }
    EXPECT_EQ(ScopedWorkerPool::current(), nullptr);
}

TEST(WorkerPool, NestedLoopRunsOnItsOwnThread) {
    WorkerPool pool(2);
    const ScopedWorkerPool scope(&pool);
    std::atomic<int> inner_calls{0}, total{0};
    parallel_for(
        cv::Range(0, 8),
        [&](const cv::Range& r) {
            for (int i = r.start; i < r.end; ++i)
                parallel_for(
                    cv::Range(0, 4),
                    [&](const cv::Range& q) {
                        ++inner_calls;
                        total += q.end - q.start;
                    },
                    4);
        },
        8);
    EXPECT_EQ(inner_calls.load(), 8);  // one unsplit call each
    EXPECT_EQ(total.load(), 32);
}

TEST(WorkerPool, RethrowsAStripesException) {
    WorkerPool pool(2);
    const ScopedWorkerPool scope(&pool);
    EXPECT_THROW(parallel_for(
                     cv::Range(0, 16),
                     [](const cv::Range& r) {
                         if (r.start <= 9 && 9 < r.end) throw std::runtime_error("stripe 9");
                     },
                     16),
                 std::runtime_error);
    // and the pool still works
    std::atomic<int> n{0};
    parallel_for(
        cv::Range(0, 16), [&](const cv::Range& r) { n += r.end - r.start; }, 16);
    EXPECT_EQ(n.load(), 16);
}

TEST(WorkerPool, TwoPoolsOnTwoThreadsAtOnce) {
    auto sum_on_own_pool = [](int threads, long& out) {
        WorkerPool pool(threads);
        const ScopedWorkerPool scope(&pool);
        for (int round = 0; round < 200; ++round) {
            std::vector<long> v(1000, 0);
            parallel_for(
                cv::Range(0, 1000),
                [&](const cv::Range& r) {
                    for (int i = r.start; i < r.end; ++i) v[std::size_t(i)] = i;
                },
                10);
            out = 0;
            for (long x : v) out += x;
        }
    };
    long a = 0, b = 0;
    std::thread t1(sum_on_own_pool, 2, std::ref(a)), t2(sum_on_own_pool, 3, std::ref(b));
    t1.join();
    t2.join();
    EXPECT_EQ(a, 999L * 1000 / 2);
    EXPECT_EQ(b, 999L * 1000 / 2);
}

// kmeans-flow=dis / dis-fine used to pin OpenCV to one thread around DIS
// (process-wide, per frame). OpenCV 4.6 cuts DIS's spatial propagation into
// a fixed number of stripes, so the flow is the same at any thread count.
TEST(OpenCvThreads, DisFlowDoesNotDependOnTheThreadCount) {
    cv::Mat a(270, 480, CV_8UC1), b;
    cv::RNG rng(7);
    rng.fill(a, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(a, a, cv::Size(0, 0), 3);
    cv::warpAffine(a, b, cv::Matx23d(1, 0.01, 2.3, -0.01, 1, 1.1), a.size());
    const int saved = cv::getNumThreads();
    for (int finest : {2, 1}) {
        cv::Ptr<cv::DISOpticalFlow> dis =
            cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_ULTRAFAST);
        dis->setFinestScale(finest);
        cv::Mat reference;
        for (int threads : {1, 2, 4, 8}) {
            cv::setNumThreads(threads);  // a test may; the core never does
            cv::Mat flow;
            dis->calc(a, b, flow);
            if (reference.empty())
                reference = flow.clone();
            else
                EXPECT_EQ(cv::norm(flow, reference, cv::NORM_INF), 0.0)
                    << threads << " threads, finest " << finest;
        }
    }
    cv::setNumThreads(saved);
}

}  // namespace
}  // namespace disstab
