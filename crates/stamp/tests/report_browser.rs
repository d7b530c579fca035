//! The run report in a real browser: `stamp solve fixtures/office1/problem.toml --report` is
//! loaded in headless Chromium through chromedriver (WebDriver, driven by `fantoccini`), stepped
//! through slice by slice, and checked: no console errors, the slice counter and the highlighted
//! task path change, the final view shows the solution.
//!
//! Without `chromium` and `chromedriver` on the PATH the test prints `SKIPPED` and passes,
//! unless `STAMP_REQUIRE_BROWSER` is set (CI sets it), when it fails. With
//! `STAMP_REPORT_SCREENSHOTS=DIR` it saves the first and the last slice as
//! `DIR/report-office1-first.png` and `DIR/report-office1-last.png`.

use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{Value, json};
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn on_path(names: &[&str]) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| names.iter().map(move |n| dir.join(n)))
        .find(|p| p.is_file())
}

/// chromedriver on a free local port, ended when dropped.
struct Driver {
    child: Child,
    port: u16,
}

impl Driver {
    fn start(binary: &Path) -> Driver {
        let port = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free port")
            .port();
        let child = Command::new(binary)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts");
        Driver { child, port }
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Chrome's console log since the last call (chromedriver's `/se/log` endpoint; WebDriver
/// classic has no standard one).
#[derive(Debug)]
struct BrowserLog;

impl fantoccini::wd::WebDriverCompatibleCommand for BrowserLog {
    fn endpoint(
        &self,
        base: &url::Url,
        session: Option<&str>,
    ) -> Result<url::Url, url::ParseError> {
        base.join(&format!("session/{}/se/log", session.unwrap_or_default()))
    }

    fn method_and_body(&self, _: &url::Url) -> (http::Method, Option<String>) {
        (
            http::Method::POST,
            Some(json!({"type": "browser"}).to_string()),
        )
    }
}

async fn connect(driver: &Driver, chromium: &Path) -> Client {
    let mut caps = serde_json::Map::new();
    caps.insert(
        "goog:chromeOptions".into(),
        json!({
            "binary": chromium,
            "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=1500,1300", "--hide-scrollbars"],
        }),
    );
    caps.insert("goog:loggingPrefs".into(), json!({"browser": "ALL"}));
    let url = format!("http://127.0.0.1:{}", driver.port);
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let attempt = ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new())
            .capabilities(caps.clone())
            .connect(&url)
            .await;
        match attempt {
            Ok(client) => return client,
            Err(e) if Instant::now() > deadline => panic!("chromedriver at {url}: {e}"),
            Err(_) => tokio::time::sleep(Duration::from_millis(200)).await,
        }
    }
}

async fn text(client: &Client, id: &str) -> String {
    client
        .find(Locator::Id(id))
        .await
        .unwrap_or_else(|e| panic!("#{id}: {e}"))
        .text()
        .await
        .expect("element text")
}

/// The proposed task path P of the slice shown, with each edge's option, as the slice panel
/// lists it.
async fn proposal_with_options(client: &Client) -> String {
    let script = r##"
        const terms = [...document.querySelectorAll("#slice dt")];
        const term = terms.find((t) => t.textContent === "proposed path P");
        return term ? term.nextElementSibling.textContent : "";
    "##;
    let value = client.execute(script, vec![]).await.expect("script runs");
    value.as_str().unwrap_or_default().to_string()
}

async fn click(client: &Client, id: &str) {
    client
        .find(Locator::Id(id))
        .await
        .unwrap_or_else(|e| panic!("#{id}: {e}"))
        .click()
        .await
        .expect("click");
}

async fn count(client: &Client, selector: &str) -> u64 {
    let script = format!("return document.querySelectorAll({selector:?}).length;");
    client
        .execute(&script, vec![])
        .await
        .expect("script runs")
        .as_u64()
        .unwrap_or(0)
}

/// Whether the explanation of a run without a solution is on screen.
async fn explanation_shown(client: &Client) -> bool {
    let script = r#"const e = document.getElementById("explanation");
        return e !== null && !e.hidden && e.offsetHeight > 0;"#;
    let value = client.execute(script, vec![]).await.expect("script runs");
    value.as_bool().unwrap_or(false)
}

/// The console entries at level SEVERE (errors, uncaught exceptions, failed loads).
async fn console_errors(client: &Client) -> Vec<String> {
    let log = client.issue_cmd(BrowserLog).await.expect("the browser log");
    log.as_array()
        .into_iter()
        .flatten()
        .filter(|e| e["level"] == "SEVERE")
        .map(|e| e["message"].as_str().unwrap_or_default().to_string())
        .collect()
}

/// `stamp solve FIXTURE --iterations N --seed 1 --report OUT`; returns its exit status (1:
/// no solution).
fn generate_report(fixture: &str, iterations: &str, out: &Path) -> Option<i32> {
    let problem = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(fixture);
    let status = Command::new(env!("CARGO_BIN_EXE_stamp"))
        .arg("solve")
        .arg(&problem)
        .args(["--iterations", iterations, "--seed", "1", "--report"])
        .arg(out)
        .stdout(Stdio::null())
        .status()
        .expect("stamp runs");
    status.code()
}

/// chromium and chromedriver, or `None` (the test is skipped) when either is not on the PATH.
fn browser() -> Option<(PathBuf, PathBuf)> {
    let chromium = on_path(&["chromium", "chromium-browser", "google-chrome"]);
    let chromedriver = on_path(&["chromedriver"]);
    let (Some(chromium), Some(chromedriver)) = (chromium, chromedriver) else {
        assert!(
            std::env::var_os("STAMP_REQUIRE_BROWSER").is_none(),
            "STAMP_REQUIRE_BROWSER is set but chromium or chromedriver is not on the PATH"
        );
        println!(
            "SKIPPED: the run report's browser test needs chromium and chromedriver on the PATH"
        );
        return None;
    };
    Some((chromium, chromedriver))
}

fn save(dir: Option<&Path>, name: &str, png: &[u8]) {
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}: a PNG");
    if let Some(dir) = dir {
        std::fs::write(dir.join(name), png).expect("the screenshot is written");
    }
}

#[tokio::test(flavor = "current_thread")]
async fn the_office1_report_replays_in_headless_chromium() {
    let Some((chromium, chromedriver)) = browser() else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let report = dir.path().join("office1.html");
    let status = generate_report("office1/problem.toml", "1000", &report);
    assert_eq!(status, Some(0), "stamp solve --report solves office1");
    let shots = std::env::var_os("STAMP_REPORT_SCREENSHOTS").map(PathBuf::from);

    let driver = Driver::start(&chromedriver);
    let client = connect(&driver, &chromium).await;
    let page = url::Url::from_file_path(&report).expect("an absolute path");
    client.goto(page.as_str()).await.expect("the report loads");

    let first_counter = text(&client, "counter").await;
    assert!(first_counter.starts_with("slice 1 / "), "{first_counter}");
    let first_path = text(&client, "proposal-path").await;
    assert!(first_path.starts_with("ROOT"), "{first_path}");
    assert!(
        count(&client, "#graph-overlay .hl-proposal").await > 0,
        "P is highlighted"
    );
    assert!(
        count(&client, "#map-overlay .start").await == 1,
        "the start footprint"
    );
    save(
        shots.as_deref(),
        "report-office1-first.png",
        &client.screenshot().await.unwrap(),
    );

    // Step until the proposed path changes (its vertices or an edge's option); the counter
    // changes at every step.
    let first_proposal = proposal_with_options(&client).await;
    assert!(!first_proposal.is_empty(), "the slice panel lists P");
    let total: usize = first_counter
        .rsplit(' ')
        .next()
        .unwrap()
        .parse()
        .expect("slice total");
    let mut changed = false;
    let mut previous = first_counter.clone();
    for _ in 1..total.min(400) {
        click(&client, "next").await;
        let counter = text(&client, "counter").await;
        assert_ne!(counter, previous, "the counter moves");
        previous = counter;
        if text(&client, "proposal-path").await != first_path
            || proposal_with_options(&client).await != first_proposal
        {
            changed = true;
            break;
        }
    }
    assert!(
        changed,
        "the proposed task path changes within {total} slices"
    );

    click(&client, "last").await;
    let final_counter = text(&client, "counter").await;
    assert!(final_counter.starts_with("final"), "{final_counter}");
    assert!(
        count(&client, "#map-overlay .solution").await > 0,
        "the solution's base path"
    );
    assert!(
        count(&client, "#map-overlay .footprint").await > 1,
        "footprints along it"
    );
    assert!(count(&client, "#graph-overlay .hl-solution").await > 0);
    assert!(
        count(&client, "#map-overlay .top-view").await > 0,
        "the arms from above at the task vertices"
    );
    assert_eq!(
        count(&client, "#explanation").await,
        0,
        "a solved run has none"
    );
    let heading = text(&client, "slice").await;
    assert!(heading.starts_with("Solution: ROOT"), "{heading}");
    save(
        shots.as_deref(),
        "report-office1-last.png",
        &client.screenshot().await.unwrap(),
    );

    let errors = console_errors(&client).await;
    client.close().await.expect("the session closes");
    assert!(errors.is_empty(), "console errors: {errors:?}");
    let _: Value = Value::Null;
}

#[tokio::test(flavor = "current_thread")]
async fn a_failed_run_s_report_explains_it_in_its_final_view() {
    let Some((chromium, chromedriver)) = browser() else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let report = dir.path().join("walled-off.html");
    let status = generate_report("tests/walled-off.toml", "300", &report);
    assert_eq!(status, Some(1), "the walled-off pen has no solution");

    let driver = Driver::start(&chromedriver);
    let client = connect(&driver, &chromium).await;
    let page = url::Url::from_file_path(&report).expect("an absolute path");
    client.goto(page.as_str()).await.expect("the report loads");
    assert!(
        !explanation_shown(&client).await,
        "the explanation waits for the final view"
    );
    click(&client, "last").await;
    assert!(
        explanation_shown(&client).await,
        "the final view shows the explanation"
    );
    let explanation = text(&client, "explanation").await;
    assert!(
        explanation.contains("Most promising route: ROOT \u{2192} pen"),
        "{explanation}"
    );
    assert!(count(&client, "#explanation table.route tr").await >= 2);
    let errors = console_errors(&client).await;
    client.close().await.expect("the session closes");
    assert!(errors.is_empty(), "console errors: {errors:?}");
}
