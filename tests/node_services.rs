//! duet-node's duet_msgs interfaces over real DDS: `/duet/throw` (duet_msgs/Throw) and `/duet/status`
//! (duet_msgs/TrackingStatus), driven by a ros2-client peer in this test process.
//!
//! The same interfaces are tested from rclpy too (tests/python/test_node_interfaces.py, with duet_msgs
//! built from `msg/` by scripts/setup_ros_interfaces.sh); this test keeps a Rust peer on them. Traffic
//! stays on 127.0.0.1 on a domain id of its own.

use std::io::{BufRead, BufReader};
use std::net::{IpAddr, Ipv4Addr};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use duet::ros::msgs::{ThrowRequest, ThrowResponse, TrackingStatus, TriggerRequest, TriggerResponse};
use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{Context, MessageTypeName, Name, NodeName, NodeOptions, QosProfile, ServiceMapping, ServiceTypeName};

struct NodeChild(Child);

impl Drop for NodeChild {
    fn drop(&mut self) {
        // SIGINT so the node shuts down cleanly; then reap it.
        interrupt(self.0.id());
        let _ = self.0.wait();
    }
}

fn interrupt(pid: u32) {
    let _ = Command::new("kill").arg("-INT").arg(pid.to_string()).status();
}

fn qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(Reliability::Reliable { when_full: WhenFull::Wait(Duration::from_millis(100)) })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

#[test]
fn throw_hits_a_character_and_shows_a_contact_impulse() {
    let domain = 150 + (std::process::id() % 80) as u16;
    let mut child = Command::new(env!("CARGO_BIN_EXE_duet-node"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .spawn()
        .expect("start duet-node");
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let _guard = NodeChild(child);
    // The banner says the node is up and on which domain; keep draining its stdout afterwards.
    let banner = lines.next().unwrap().unwrap();
    assert!(banner.contains(&format!("domain {domain}")), "{banner}");
    std::thread::spawn(move || lines.for_each(drop));

    let participant = DomainParticipantBuilder::new(domain)
        .with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)])
        .build()
        .unwrap();
    let context = Context::from_domain_participant(participant).unwrap();
    let mut node = context.new_node(NodeName::new("/test", "throw_client").unwrap(), NodeOptions::new()).unwrap();
    let topic = node
        .create_topic(&Name::new("/duet", "status").unwrap(), MessageTypeName::new("duet_msgs", "TrackingStatus"), &qos())
        .unwrap();
    let status = node.create_subscription::<TrackingStatus>(&topic, Some(qos())).unwrap();
    let throw = node
        .create_client::<ThrowRequest, ThrowResponse>(ServiceMapping::Enhanced, &Name::new("/duet", "throw").unwrap(),
            &ServiceTypeName::new("duet_msgs", "Throw"), qos(), qos())
        .unwrap();
    let reset = node
        .create_client::<TriggerRequest, TriggerResponse>(ServiceMapping::Enhanced,
            &Name::new("/duet", "reset").unwrap(), &ServiceTypeName::new("std_srvs", "Trigger"), qos(), qos())
        .unwrap();
    let rt = tokio::runtime::Runtime::new().unwrap();
    rt.spawn(node.spinner().unwrap().spin());

    rt.block_on(async {
        tokio::time::timeout(Duration::from_secs(30), throw.wait_for_service(&node)).await.expect("throw service");
        // Status arrives and carries both characters.
        let first = tokio::time::timeout(Duration::from_secs(10), status.async_take()).await.unwrap().unwrap().0;
        assert_eq!(first.characters.len(), 2);
        assert_eq!(first.characters[0].name, "a");
        // The shipped parameter file's default policy drives the characters.
        assert!(first.controller.starts_with("policy policies/progressive"), "{}", first.controller);

        // A bad request is refused, naming the field.
        let bad = ThrowRequest { mass: 5.0, speed: 8.0, character: "c".into(), body: "Chest".into() };
        let r = tokio::time::timeout(Duration::from_secs(10), throw.async_call_service(bad)).await.unwrap().unwrap();
        assert!(!r.success && r.message.starts_with("character"), "{r:?}");

        let req = ThrowRequest { mass: 5.0, speed: 8.0, character: "b".into(), body: "Chest".into() };
        let r = tokio::time::timeout(Duration::from_secs(10), throw.async_call_service(req)).await.unwrap().unwrap();
        assert!(r.success && r.object_id == 0, "{r:?}");
        // The ball starts 2 m in front of b's chest and flies at 8 m/s. The characters face each other 1 m
        // apart, so it meets a's back on the way: whichever it hits must report an object contact impulse.
        let end = Instant::now() + Duration::from_secs(5);
        let mut hit = [0.0f64; 2];
        while Instant::now() < end && hit.iter().all(|h| *h <= 0.0) {
            if let Ok(Ok((s, _))) = tokio::time::timeout(Duration::from_secs(1), status.async_take()).await {
                for (h, c) in hit.iter_mut().zip(&s.characters) {
                    *h = h.max(c.object_contact_impulse);
                }
            }
        }
        assert!(hit.iter().any(|h| *h > 0.1), "object contact impulse on a, b: {hit:?}");

        let r = tokio::time::timeout(Duration::from_secs(10), reset.async_call_service(TriggerRequest::default()))
            .await
            .unwrap()
            .unwrap();
        assert!(r.success, "{r:?}");
    });
}
