//! The simulated world in `{w}`: static boxes (tables, a container, a
//! shelf), movable boxes (objects to pick, placed and moved by the
//! scenario) and people.

use crate::geometry::{Cuboid, Shape};
use crate::spatial::Pose;

use super::people::Person;

/// Identifies a static box of a [`World`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BoxId(pub usize);

/// Identifies a movable object of a [`World`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ObjectId(pub usize);

/// Identifies a person of a [`World`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PersonId(pub usize);

/// Any obstacle of a [`World`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Obstacle {
    /// A static box.
    Box(BoxId),
    /// A movable object.
    Object(ObjectId),
    /// A person.
    Person(PersonId),
}

#[derive(Clone, Debug, PartialEq)]
struct Object {
    name: String,
    shape: Cuboid,
    present: bool,
}

/// Static boxes, movable objects and people, all in `{w}`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct World {
    boxes: Vec<(String, Cuboid)>,
    objects: Vec<Object>,
    people: Vec<(String, Person)>,
}

impl World {
    /// An empty world (just the floor, which is not an obstacle).
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a static box (given in `{w}`).
    pub fn add_box(&mut self, name: impl Into<String>, shape: Cuboid) -> BoxId {
        self.boxes.push((name.into(), shape));
        BoxId(self.boxes.len() - 1)
    }

    /// Adds a movable object (a box given in `{w}`), present.
    pub fn add_object(&mut self, name: impl Into<String>, shape: Cuboid) -> ObjectId {
        self.objects.push(Object {
            name: name.into(),
            shape,
            present: true,
        });
        ObjectId(self.objects.len() - 1)
    }

    /// Adds a person.
    pub fn add_person(&mut self, name: impl Into<String>, person: Person) -> PersonId {
        self.people.push((name.into(), person));
        PersonId(self.people.len() - 1)
    }

    /// Moves an object: its box frame is placed at `world_from_object`.
    ///
    /// # Panics
    /// If `id` was issued by another world with more objects.
    pub fn set_object_pose(&mut self, id: ObjectId, world_from_object: Pose) {
        self.objects[id.0].shape.frame_from_box = world_from_object;
    }

    /// Takes an object out of the world (`false`: neither seen by the
    /// sensors nor measured by ground truth, e.g. while the robot models it
    /// as its held body) or puts it back (`true`).
    ///
    /// # Panics
    /// If `id` was issued by another world with more objects.
    pub fn set_object_present(&mut self, id: ObjectId, present: bool) {
        self.objects[id.0].present = present;
    }

    /// An object's box in `{w}`.
    ///
    /// # Panics
    /// If `id` was issued by another world with more objects.
    pub fn object(&self, id: ObjectId) -> &Cuboid {
        &self.objects[id.0].shape
    }

    /// A static box in `{w}`.
    ///
    /// # Panics
    /// If `id` was issued by another world with more boxes.
    pub fn static_box(&self, id: BoxId) -> &Cuboid {
        &self.boxes[id.0].1
    }

    /// A person.
    ///
    /// # Panics
    /// If `id` was issued by another world with more people.
    pub fn person(&self, id: PersonId) -> &Person {
        &self.people[id.0].1
    }

    /// A person, to start it or change it.
    ///
    /// # Panics
    /// If `id` was issued by another world with more people.
    pub fn person_mut(&mut self, id: PersonId) -> &mut Person {
        &mut self.people[id.0].1
    }

    /// Ids of all people, in order.
    pub fn people(&self) -> impl Iterator<Item = PersonId> + '_ {
        (0..self.people.len()).map(PersonId)
    }

    /// Advances every started person by `dt` `[s]`.
    pub fn step(&mut self, dt: f64) {
        for (_, p) in &mut self.people {
            p.step(dt);
        }
    }

    /// The name an obstacle was added with.
    ///
    /// # Panics
    /// If the id was issued by another world.
    pub fn name(&self, obstacle: Obstacle) -> &str {
        match obstacle {
            Obstacle::Box(BoxId(i)) => &self.boxes[i].0,
            Obstacle::Object(ObjectId(i)) => &self.objects[i].name,
            Obstacle::Person(PersonId(i)) => &self.people[i].0,
        }
    }

    /// The first obstacle named `name` (boxes, then objects, then people).
    pub fn find(&self, name: &str) -> Option<Obstacle> {
        self.obstacle_names().find(|(_, n)| *n == name).map(|(o, _)| o)
    }

    fn obstacle_names(&self) -> impl Iterator<Item = (Obstacle, &str)> + '_ {
        let boxes = self
            .boxes
            .iter()
            .enumerate()
            .map(|(i, b)| (Obstacle::Box(BoxId(i)), b.0.as_str()));
        let objects = self
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| (Obstacle::Object(ObjectId(i)), o.name.as_str()));
        let people = self
            .people
            .iter()
            .enumerate()
            .map(|(i, p)| (Obstacle::Person(PersonId(i)), p.0.as_str()));
        boxes.chain(objects).chain(people)
    }

    /// Every obstacle present, with its shape in `{w}`: static boxes, the
    /// objects present, then people.
    pub fn obstacles(&self) -> impl Iterator<Item = (Obstacle, Shape)> + '_ {
        let boxes = self
            .boxes
            .iter()
            .enumerate()
            .map(|(i, b)| (Obstacle::Box(BoxId(i)), Shape::Cuboid(b.1)));
        let objects = self
            .objects
            .iter()
            .enumerate()
            .filter(|(_, o)| o.present)
            .map(|(i, o)| (Obstacle::Object(ObjectId(i)), Shape::Cuboid(o.shape)));
        let people = self
            .people
            .iter()
            .enumerate()
            .map(|(i, p)| (Obstacle::Person(PersonId(i)), Shape::Capsule(p.1.shape())));
        boxes.chain(objects).chain(people)
    }
}
