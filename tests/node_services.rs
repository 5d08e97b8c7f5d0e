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

use duet::ros::msgs::{
    MultiDOFJointState, ThrowRequest, ThrowResponse, Time, TrackingStatus, TriggerRequest,
    TriggerResponse,
};
use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{
    Context, MessageTypeName, Name, NodeName, NodeOptions, QosProfile, ServiceMapping,
    ServiceTypeName,
};

struct NodeChild(Child);

impl Drop for NodeChild {
    fn drop(&mut self) {
        // SIGINT so the node shuts down cleanly; then reap it.
        interrupt(self.0.id());
        let _ = self.0.wait();
    }
}

fn interrupt(pid: u32) {
    let _ = Command::new("kill")
        .arg("-INT")
        .arg(pid.to_string())
        .status();
}

fn qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Wait(Duration::from_millis(100)),
        })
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
    let mut node = context
        .new_node(
            NodeName::new("/test", "throw_client").unwrap(),
            NodeOptions::new(),
        )
        .unwrap();
    let topic = node
        .create_topic(
            &Name::new("/duet", "status").unwrap(),
            MessageTypeName::new("duet_msgs", "TrackingStatus"),
            &qos(),
        )
        .unwrap();
    let status = node
        .create_subscription::<TrackingStatus>(&topic, Some(qos()))
        .unwrap();
    let joint_state_type = || MessageTypeName::new("sensor_msgs", "MultiDOFJointState");
    let state_topic = node
        .create_topic(
            &Name::new("/duet", "state").unwrap(),
            joint_state_type(),
            &qos(),
        )
        .unwrap();
    let state = node
        .create_subscription::<MultiDOFJointState>(&state_topic, Some(qos()))
        .unwrap();
    let reference_topic = node
        .create_topic(
            &Name::new("/duet", "reference").unwrap(),
            joint_state_type(),
            &qos(),
        )
        .unwrap();
    let reference = node
        .create_publisher::<MultiDOFJointState>(&reference_topic, Some(qos()))
        .unwrap();
    let throw = node
        .create_client::<ThrowRequest, ThrowResponse>(
            ServiceMapping::Enhanced,
            &Name::new("/duet", "throw").unwrap(),
            &ServiceTypeName::new("duet_msgs", "Throw"),
            qos(),
            qos(),
        )
        .unwrap();
    let reset = node
        .create_client::<TriggerRequest, TriggerResponse>(
            ServiceMapping::Enhanced,
            &Name::new("/duet", "reset").unwrap(),
            &ServiceTypeName::new("std_srvs", "Trigger"),
            qos(),
            qos(),
        )
        .unwrap();
    let rt = tokio::runtime::Runtime::new().unwrap();
    rt.spawn(node.spinner().unwrap().spin());

    // /duet/reset, answered with success (the test calls it before the throw and at its end).
    let reset_ok = || async {
        let r = tokio::time::timeout(
            Duration::from_secs(10),
            reset.async_call_service(TriggerRequest::default()),
        )
        .await
        .unwrap()
        .unwrap();
        assert!(r.success, "{r:?}");
    };

    rt.block_on(async {
        tokio::time::timeout(Duration::from_secs(30), throw.wait_for_service(&node))
            .await
            .expect("throw service");
        // Status arrives and carries both characters.
        let first = tokio::time::timeout(Duration::from_secs(10), status.async_take())
            .await
            .unwrap()
            .unwrap()
            .0;
        assert_eq!(first.characters.len(), 2);
        assert_eq!(first.characters[0].name, "a");
        // The shipped parameter file's default policy drives the characters.
        assert!(
            first.controller.starts_with("policy policies/progressive"),
            "{}",
            first.controller
        );

        // A bad request is refused, naming the field.
        let bad = ThrowRequest {
            mass: 5.0,
            speed: 8.0,
            character: "c".into(),
            body: "Chest".into(),
        };
        let r = tokio::time::timeout(Duration::from_secs(10), throw.async_call_service(bad))
            .await
            .unwrap()
            .unwrap();
        assert!(!r.success && r.message.starts_with("character"), "{r:?}");

        // The characters hold still for the throw: the node's own state, streamed back as the reference
        // (the demo walks them; a ball aimed at a moving chest can miss, or land as a loop restart
        // teleports them, which made the outcome depend on when the throw arrived). The state is taken
        // right after a reset, so the pose held is the demo's first frame (both standing face to face,
        // a held frame the shipped policy is trained on), not whatever frame the demo was at when this
        // test subscribed: a pose from the middle of a motion, held, is lost by most policies (2026-12-18:
        // of the eleven training pairs' middle frames, held, the six-pair default held 3 and the
        // eight-pair one 5; on the demo's state at the old moment an eight-pair student that was not
        // shipped drifted off and the ball missed both characters).
        reset_ok().await;
        // Drop the states queued before the reset, and the one that may have been on its way.
        while let Ok(Ok(_)) =
            tokio::time::timeout(Duration::from_millis(5), state.async_take()).await
        {}
        for _ in 0..2 {
            tokio::time::timeout(Duration::from_secs(10), state.async_take())
                .await
                .unwrap()
                .unwrap();
        }
        let mut pose = tokio::time::timeout(Duration::from_secs(10), state.async_take())
            .await
            .unwrap()
            .unwrap()
            .0;
        let mut k = 0u32;
        let mut stream = |pose: &mut MultiDOFJointState| {
            k += 1;
            pose.header.stamp = Time::from_secs(1000.0 + k as f64 / 30.0);
            reference.publish(pose.clone()).unwrap();
        };
        let held_from = Instant::now();
        while held_from.elapsed() < Duration::from_secs(1) {
            stream(&mut pose);
            tokio::time::sleep(Duration::from_millis(33)).await;
        }

        let req = ThrowRequest {
            mass: 5.0,
            speed: 8.0,
            character: "b".into(),
            body: "Chest".into(),
        };
        let r = tokio::time::timeout(Duration::from_secs(10), throw.async_call_service(req))
            .await
            .unwrap()
            .unwrap();
        assert!(r.success && r.object_id == 0, "{r:?}");
        // The ball starts 2 m in front of b's chest and flies at 8 m/s: whichever character it hits on the
        // way must report an object contact impulse.
        let end = Instant::now() + Duration::from_secs(5);
        let mut hit = [0.0f64; 2];
        let mut sources = std::collections::BTreeSet::new();
        while Instant::now() < end && hit.iter().all(|h| *h <= 0.0) {
            stream(&mut pose);
            if let Ok(Ok((s, _))) =
                tokio::time::timeout(Duration::from_millis(33), status.async_take()).await
            {
                sources.insert(s.reference_source.clone());
                for (h, c) in hit.iter_mut().zip(&s.characters) {
                    *h = h.max(c.object_contact_impulse);
                }
            }
        }
        assert!(
            sources.contains("stream"),
            "the held pose is tracked: sources {sources:?}"
        );
        assert!(
            hit.iter().any(|h| *h > 0.1),
            "object contact impulse on a, b: {hit:?}"
        );

        reset_ok().await;
    });
}
